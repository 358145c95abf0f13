"""The start of a step from the gait's earlier cycle (``predictor = 'cycle'``)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from solver import ParameterError, Parameters, Solver, SolverState
from solver import predictor as pr
from solver.cavitation.condition import unsigned
from solver.gait import cup_frame_inputs

TIGHT: dict[str, Any] = {'tol_N': 1e-4, 'tol_p': 1e-6}


def _memory(m: int, shape: tuple[int, int] = (5, 5)) -> pr.Memory:
    mem = pr.empty(shape)
    for i in range(m):
        k = pr.key(
            np.array([0.0, 1000.0 + 100.0 * i, 0.0]),
            np.array([0.0, 0.0, 1.0]),
            np.zeros(3),
            np.zeros(3),
        )
        mem = pr.remember(mem, 0.1 * i, k, np.full(shape, float(i)), np.array([0.0, i, 0.0]))
    return mem


def test_a_match_must_be_old_enough_near_enough_and_have_an_entry_before_it() -> None:
    mem = _memory(10)  # entries at 0.0 ... 0.9 s, loads 1000 ... 1900 N
    k = pr.key(np.array([0.0, 1310.0, 0.0]), np.array([0.0, 0.0, 1.0]), np.zeros(3), np.zeros(3))
    assert pr.match(mem, 0.9, k) == 3  # 0.6 s old
    assert pr.match(mem, 0.7, k) is None  # entry 3 is 0.4 s old; the older ones are 8 % off
    far = pr.key(np.array([0.0, 2500.0, 0.0]), np.array([0.0, 0.0, 1.0]), np.zeros(3), np.zeros(3))
    assert pr.match(mem, 5.0, far) is None
    first = pr.key(
        np.array([0.0, 1000.0, 0.0]), np.array([0.0, 0.0, 1.0]), np.zeros(3), np.zeros(3)
    )
    assert pr.match(mem, 5.0, first) is None  # entry 0 has none before it; entry 1 is 10 % off


def test_the_start_is_the_match_corrected_by_the_change_since() -> None:
    mem = _memory(6)
    p, n = pr.start(mem, 4, np.full((5, 5), 7.0), np.array([0.0, 2.0, 0.0]))
    assert np.all(p == 4.0 + (7.0 - 3.0)) and np.allclose(n, [0.0, 4.0 + 2.0 - 3.0, 0.0])


def test_the_memory_keeps_the_last_seconds_only() -> None:
    mem = _memory(3)
    k = pr.key(np.ones(3), np.ones(3), np.ones(3), np.ones(3))
    later = pr.remember(mem, 0.1 + pr.MEMORY_S, k, np.zeros((5, 5)), np.zeros(3))
    assert list(later.t) == [0.2, 0.1 + pr.MEMORY_S]
    assert later.pressure.dtype == np.float32 and later.pressure.shape == (2, 5, 5)


def _cycles(P: Parameters, cycles: int) -> tuple[list[Any], Solver]:
    N, W, dt = cup_frame_inputs(P, samples_per_cycle=40)
    s = Solver(P)
    out = [[s.step(load=N[k], omega=W[k], dt=dt) for k in range(len(N))] for _ in range(cycles)]
    return out, s


def test_an_identical_cycle_takes_fewer_updates_and_gives_the_same_answers() -> None:
    setting = {'n_theta': 17, 'n_phi': 17, 'substeps': 2, **TIGHT}
    rate, _ = _cycles(Parameters(**setting), 3)
    cycle, _ = _cycles(Parameters(**setting, predictor='cycle'), 3)
    updates = [sum(r.iterations for r in c) for c in (rate[-1], cycle[-1])]
    assert updates[1] < 0.8 * updates[0]
    # the first cycle has no earlier one: the same steps as the rate predictor's
    assert [r.iterations for r in cycle[0]] == [r.iterations for r in rate[0]]
    for a, b in zip(rate[-1], cycle[-1], strict=True):
        scale = np.linalg.norm(a.eccentricity)
        assert np.linalg.norm(a.eccentricity - b.eccentricity) <= 1e-3 * scale
        assert b.p_max == pytest.approx(a.p_max, rel=2e-3)
    wear = [sum(r.wear_volume_increment for r in c[-1]) for c in (rate, cycle)]
    assert wear[1] == pytest.approx(wear[0], rel=1e-2)


def test_mass_conserving_the_memory_carries_the_cavity_and_starts_near_the_answer() -> None:
    """The remembered field is p - PRESSURE_SCALE r: a start of both from the last cycle
    keeps the complementarity, so the first residual of a walking step is small."""
    setting: dict[str, Any] = {
        'n_theta': 17,
        'n_phi': 17,
        'grid_grading': 2.0,
        'substeps': 2,
        'tol_N': 1e-3,
    }
    P = Parameters(**setting, cavitation='jfo')
    rate, _ = _cycles(P, 3)
    cycle, s = _cycles(P.replace(predictor='cycle'), 3)
    first = [np.median([r.pressure_residuals[0] for r in c[-1]]) for c in (rate, cycle)]
    assert first[1] < 0.05 * first[0]
    updates = [sum(r.iterations for r in c[-1]) for c in (rate, cycle)]
    assert updates[1] < 0.8 * updates[0]
    # the newest entry is the last step's answer, p and r in one field
    state = s.state
    last = state.memory_pressure[-1].astype(float)
    assert np.min(last) < 0.0 < np.max(last)
    p, r = unsigned(last)
    assert np.allclose(p, state.pressure, rtol=1e-6, atol=1e-2)
    assert np.allclose(r, state.cavity, atol=1e-6)
    wear = [sum(x.wear_volume_increment for x in c[-1]) for c in (rate, cycle)]
    assert wear[1] == pytest.approx(wear[0], rel=1e-2)


def test_a_rest_neither_ages_nor_fills_the_memory() -> None:
    """A stand longer than the memory's span: the next bout starts from the one before."""
    P = Parameters(n_theta=15, n_phi=15, substeps=2, tol_N=1e-3, predictor='cycle')
    N, W, dt = cup_frame_inputs(P, samples_per_cycle=40)
    s = Solver(P)
    walks = [[s.step(load=N[k], omega=W[k], dt=dt) for k in range(len(N))] for _ in range(3)]
    s.step(load=N[0], omega=np.zeros(3), dt=dt)  # its first substep still turns
    before = s.state
    for _ in range(int(1.5 * pr.MEMORY_S / dt)):
        s.step(load=N[0], omega=np.zeros(3), dt=dt)
    after = s.state
    assert after.clock == before.clock
    assert np.array_equal(after.memory_t, before.memory_t)
    walk = [s.step(load=N[k], omega=W[k], dt=dt) for k in range(len(N))]
    # the bout after the rest starts from the last one (an emptied memory: 411 updates,
    # as many as the first cycle from rest; the rest's run-in costs a few more than 123)
    updates = [sum(r.iterations for r in c) for c in (walks[0], walks[-1], walk)]
    assert updates[1] < updates[2] < 0.5 * updates[0]
    assert not pr.still(W[np.argmin(np.linalg.norm(W, axis=1))])  # walking never rests


def test_a_state_with_its_memory_resumes_to_the_bit() -> None:
    P = Parameters(n_theta=13, n_phi=13, substeps=2, predictor='cycle')
    N, W, dt = cup_frame_inputs(P, samples_per_cycle=30)
    s = Solver(P)
    for k in range(len(N)):
        s.step(load=N[k], omega=W[k], dt=dt)
    saved = SolverState.from_arrays(s.state.to_arrays())
    assert saved.memory_t.size > 0 and saved.memory_pressure.shape[1:] == (13, 13)
    a = [s.step(load=N[k], omega=W[k], dt=dt) for k in range(10)]
    t = Solver(P)
    t.restore(saved)
    b = [t.step(load=N[k], omega=W[k], dt=dt) for k in range(10)]
    assert all(np.array_equal(x.pressure, y.pressure) for x, y in zip(a, b, strict=True))
    assert [x.iterations for x in a] == [y.iterations for y in b]


def test_an_unknown_predictor_is_refused_by_name() -> None:
    with pytest.raises(ParameterError, match=r"predictor.*'cycles'.*rate.*cycle"):
        Parameters(predictor='cycles')  # type: ignore[arg-type]


def test_a_ring_keeps_what_copying_keeps_and_leaves_earlier_memories_alone() -> None:
    ring = pr.Ring()
    copied, ringed = pr.empty((3, 3)), pr.empty((3, 3))
    k = pr.key(np.ones(3), np.ones(3), np.ones(3), np.ones(3))
    handed: list[tuple[pr.Memory, pr.Memory]] = []
    t = 0.0
    for i in range(200):
        if i % 37 == 36:  # a retry: the step goes again from the memory before the last
            copied, ringed = handed[-2]
        t += 0.03
        p, n = np.full((3, 3), float(i)), np.array([0.0, float(i), 0.0])
        copied = pr.remember(copied, t, k, p, n)
        ringed = pr.remember(ringed, t, k, p, n, ring)
        handed.append((copied, ringed))
    for a, b in handed:  # every memory handed out is still what it was when handed out
        for x, y in zip(pr._arrays(a), pr._arrays(b), strict=True):
            assert np.array_equal(x, y) and x.dtype == y.dtype
    assert np.all(np.diff(copied.t) > 0) and copied.t[0] > t - pr.MEMORY_S
    assert copied.t.size > 0.9 * pr.MEMORY_S / 0.03


def test_the_pressure_starts_from_the_start_that_was_nearer_at_the_last_match() -> None:
    p = np.full((5, 5), 100.0)
    start = pr.Start(p, (np.zeros(3),), None, None, p + 1.0, p + 5.0)
    assert pr.rate_nearer(start, p)
    assert not pr.rate_nearer(start._replace(matched=p - 0.5), p)
    # in the second cycle from rest some steps start from each; the flag survives a checkpoint
    P = Parameters(n_theta=13, n_phi=13, substeps=2, predictor='cycle')
    N, W, dt = cup_frame_inputs(P, samples_per_cycle=30)
    s = Solver(P)
    flags = []
    for _ in range(2):
        for k in range(len(N)):
            s.step(load=N[k], omega=W[k], dt=dt)
            flags.append(s.state.rate_start)
            assert SolverState.from_arrays(s.state.to_arrays()).rate_start == flags[-1]
    assert not any(flags[: len(N) // 2])  # nothing to match in the first half-second
    assert any(flags) and not all(flags[len(N) :])


def test_a_state_sent_by_its_new_entries_rebuilds_the_whole_state() -> None:
    """What a solver in another process sends with each answer (``Solver.state_since``: the
    memory cut to the entries newer than the receiver's newest) merged into the receiver's
    copy gives the sender's whole state, every step, to the bit."""
    P = Parameters(n_theta=11, n_phi=11, predictor='cycle', cavitation='jfo')
    N, W, dt = cup_frame_inputs(P, samples_per_cycle=12)
    s = Solver(P)
    copy = s.state
    for i in range(30):
        s.step(load=N[i % 12], omega=W[i % 12], dt=dt)
        copy = pr.merged(copy, s.state_since(pr.last_time(copy)))
        whole, rebuilt = s.state.to_arrays(), copy.to_arrays()
        assert whole.keys() == rebuilt.keys()
        assert all(np.array_equal(whole[k], rebuilt[k]) for k in whole)
    assert s.state.memory_t.size > 12  # more than a cycle was sent by its parts
