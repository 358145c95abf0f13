"""Substeps (``Parameters.substeps``): one sample interval in several backward-Euler steps."""

from __future__ import annotations

import numpy as np
import pytest

from bench.time_step import differences, run
from solver import ConvergenceError, ParameterError, Parameters, Solver, SolverState
from solver.gait import cup_frame_inputs


def test_substeps_are_backward_euler_steps_with_inputs_linear_in_time() -> None:
    P = Parameters(n_theta=15, n_phi=15)
    N, W, dt = cup_frame_inputs(P)
    sub = Solver(P.replace(substeps=3))
    plain = Solver(P)
    for k in range(6):
        got = sub.step(load=N[k], omega=W[k], dt=dt)
        wear_before = plain.state.wear_depth
        N0, W0 = (N[k - 1], W[k - 1]) if k else (N[k], W[k])  # held before the first sample
        for i, a in ((1, 1 / 3), (2, 2 / 3), (3, 1.0)):
            last = i == 3
            expected = plain.step(
                load=N[k] if last else N0 + a * (N[k] - N0),
                omega=W[k] if last else W0 + a * (W[k] - W0),
                dt=dt / 3,
            )
    assert np.array_equal(got.eccentricity, expected.eccentricity)
    assert np.array_equal(got.total_pressure, expected.total_pressure)
    assert got.wear_volume == expected.wear_volume
    # the sample's answer counts the work and the wear of all three
    assert got.wear_volume_increment == pytest.approx(
        expected.wear_volume - _volume(plain, wear_before), rel=1e-12
    )
    assert sub.state.steps == plain.state.steps == 18
    assert np.array_equal(sub.state.last_load, N[5])
    assert np.array_equal(sub.state.last_omega, W[5])


def test_after_a_gap_substeps_hold_the_samples_inputs() -> None:
    P = Parameters(n_theta=15, n_phi=15)
    N, W, dt = cup_frame_inputs(P)
    sub, plain = Solver(P.replace(substeps=3)), Solver(P)
    sub.step(load=N[0], omega=W[0], dt=dt)
    for _ in range(3):  # held before the first sample too
        plain.step(load=N[0], omega=W[0], dt=dt / 3)
    # the stream resumes at sample 30: nothing is known of the inputs in between
    got = sub.step(load=N[30], omega=W[30], dt=dt, after_gap=True)
    for _ in range(3):
        expected = plain.step(load=N[30], omega=W[30], dt=dt / 3)
    assert np.array_equal(got.eccentricity, expected.eccentricity)
    assert np.array_equal(got.total_pressure, expected.total_pressure)
    # and the next sample interpolates from this one again
    assert np.array_equal(sub.state.last_load, N[30])


def _volume(s: Solver, wear: np.ndarray) -> float:
    from solver.reynolds import volume

    return volume(s.grid, s.parameters.cup_radius, wear)


def test_substeps_of_coarse_samples_come_close_to_finer_sampling() -> None:
    # the second cycle on 21 x 21 nodes: 70 samples with 2 substeps each against 140
    # samples; what is left is the linear interpolation of the inputs
    fine = run(21, 140, warm_cycles=1)
    plain = run(21, 70, warm_cycles=1)
    sub = run(21, 70, warm_cycles=1, substeps=2)
    assert differences(sub, fine)[0] < 0.5 * differences(plain, fine)[0]


def test_a_failed_substep_leaves_the_state_as_before_the_sample(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    P = Parameters(n_theta=15, n_phi=15, substeps=4)
    N, W, dt = cup_frame_inputs(P)
    s = Solver(P)
    for k in range(8):
        s.step(load=N[k], omega=W[k], dt=dt)
    before = s.state.to_arrays()
    advance, calls = s._advance, []

    def third_fails(*args: object) -> object:
        calls.append(args)
        if len(calls) >= 3:  # after two substeps that moved the state on; retries fail too
            msg = 'substep 3 did not converge'
            raise ConvergenceError(msg)
        return advance(*args)  # type: ignore[arg-type]

    monkeypatch.setattr(s, '_advance', third_fails)
    with pytest.raises(ConvergenceError, match=r'substep 3 .*; retried in 8 and 16 substeps'):
        s.step(load=N[8], omega=W[8], dt=dt)
    after = s.state.to_arrays()
    assert before.keys() == after.keys()
    assert all(np.array_equal(before[k], after[k]) for k in before)
    monkeypatch.undo()
    again = Solver(P)
    again.restore(SolverState.from_arrays(before))
    assert np.array_equal(
        s.step(load=N[8], omega=W[8], dt=dt).eccentricity,
        again.step(load=N[8], omega=W[8], dt=dt).eccentricity,
    )


def test_the_last_inputs_survive_a_round_trip_and_may_be_missing() -> None:
    P = Parameters(n_theta=9, n_phi=9, substeps=2)
    s = Solver(P)
    s.step(load=[0.0, 800.0, 0.0], omega=[0.0, 0.0, 1.0], dt=0.01)
    arrays = s.state.to_arrays()
    back = SolverState.from_arrays(arrays)
    assert np.array_equal(back.last_load, [0.0, 800.0, 0.0])
    older = {k: v for k, v in arrays.items() if k not in ('last_load', 'last_omega')}
    assert SolverState.from_arrays(older).last_load.size == 0
    with pytest.raises(ParameterError, match=r"'last_omega' has 2 values, not 3"):
        SolverState.from_arrays({**arrays, 'last_omega': np.zeros(2)})


def _jump(P: Parameters, samples: int = 20) -> list:
    """Constant load and rotation, with the load jumping 1 -> 2.5 kN at sample 10."""
    s = Solver(P)
    d = np.array([0.3, 1.0, 0.2]) / np.linalg.norm([0.3, 1.0, 0.2])
    return [
        s.step(load=(1000.0 if k < 10 else 2500.0) * d, omega=[0.0, 0.0, 1.5], dt=1 / 70)
        for k in range(samples)
    ]


def test_the_adaptive_step_refines_at_a_load_jump_and_not_elsewhere() -> None:
    P = Parameters(n_theta=17, n_phi=17, substep_tol=0.01, max_substeps=16)
    results = _jump(P)
    used = [r.substeps for r in results]
    assert max(used[:10]) == 2  # the calm stretch: the least step doubling can do
    assert used[10] >= 8  # the squeeze transient of the jump
    assert used[10:14] == sorted(used[10:14], reverse=True)  # and back down, halving
    assert max(used[15:]) == 2
    assert all(r.substep_error <= 1.0 for i, r in enumerate(results) if used[i] < 16)
    # the refined answer at the jump is closer to a finely stepped one than 2 substeps are
    fine = _jump(P.replace(substep_tol=0.0, substeps=32), 11)[10].eccentricity
    fixed = _jump(P.replace(substep_tol=0.0, substeps=2), 11)[10].eccentricity
    adaptive = results[10].eccentricity
    assert np.linalg.norm(adaptive - fine) < 0.3 * np.linalg.norm(fixed - fine)


def test_the_adaptive_step_resumes_bit_identically() -> None:
    P = Parameters(n_theta=13, n_phi=13, substep_tol=0.01, max_substeps=8)
    N, W, dt = cup_frame_inputs(P)
    a = Solver(P)
    for k in range(5):
        a.step(load=N[k], omega=W[k], dt=dt)
    b = Solver(P)
    b.restore(SolverState.from_arrays(a.state.to_arrays()))
    assert b.state.substeps_used == a.state.substeps_used >= 2 and b.state.wear_scale > 0
    ra, rb = (x.step(load=N[5], omega=W[5], dt=dt) for x in (a, b))
    assert np.array_equal(ra.eccentricity, rb.eccentricity) and ra.substeps == rb.substeps


def test_the_adaptive_step_needs_room_to_double() -> None:
    with pytest.raises(ParameterError, match='max_substeps = 4: must be at least 2 x substeps'):
        Parameters(substeps=4, max_substeps=4, substep_tol=0.01)
    with pytest.raises(ParameterError, match=r'substep_tol = -0\.1: must not be negative'):
        Parameters(substep_tol=-0.1)


def test_a_sample_that_fails_is_retried_in_more_substeps(monkeypatch: pytest.MonkeyPatch) -> None:
    P = Parameters(n_theta=15, n_phi=15, substeps=2)
    N, W, dt = cup_frame_inputs(P)
    s = Solver(P)
    for k in range(6):
        s.step(load=N[k], omega=W[k], dt=dt)
    before = s.state
    advance = s._advance

    def long_steps_fail(w: object, step: float, *rest: object) -> object:
        if step > dt / 3:  # the two substeps of the first attempt
            msg = 'no convergence in dt/2'
            raise ConvergenceError(msg)
        return advance(w, step, *rest)  # type: ignore[arg-type]

    monkeypatch.setattr(s, '_advance', long_steps_fail)
    r = s.step(load=N[6], omega=W[6], dt=dt)
    assert r.retries == 1 and r.substeps == 4
    monkeypatch.undo()
    four = Solver(P.replace(substeps=4))
    four.restore(before)
    expected = four.step(load=N[6], omega=W[6], dt=dt)
    assert np.array_equal(r.eccentricity, expected.eccentricity)
    assert s.step(load=N[7], omega=W[7], dt=dt).retries == 0
