"""The default algorithm: the joint Newton loop on (p, n), its reuse of factorisations and
its fallback to the nested scheme."""

from __future__ import annotations

import numpy as np
import pytest

import solver.coupled as coupled
from solver import Parameters, Solver
from solver.gait import cup_frame_inputs
from solver.newton import History, StepProblem, solve_pressure

P = Parameters(n_theta=17, n_phi=17, tol_N=1e-4, start='separated')
"""The paper's run (centred start): full film first, then mixed. From rest (the default
start) the whole first cycle is mixed, and on this grid at this tolerance 9 of its 70 steps
fall back to the nested scheme (docs/physics.md)."""


def _run(steps: int, P: Parameters = P) -> tuple[Solver, list]:
    N, W, dt = cup_frame_inputs(P)
    s = Solver(P)
    return s, [s.step(load=N[k], omega=W[k], dt=dt) for k in range(steps)]


def test_joint_loop_needs_no_fallback_over_a_gait_cycle(monkeypatch) -> None:
    def no_fallback(*args, **kwargs):
        raise AssertionError('the joint loop fell back to the nested scheme')

    monkeypatch.setattr(coupled, 'solve_nested', no_fallback)
    _, results = _run(70)
    assert all(r.converged for r in results)
    # chord steps near convergence reuse the last factorisation
    assert all(r.factorizations <= r.linear_solves for r in results)
    assert sum(r.factorizations for r in results) < sum(r.linear_solves for r in results)


def test_answer_is_the_fixed_point_of_the_papers_pressure_newton() -> None:
    # the joint loop must converge to what the paper's projected Newton (38) converges to
    # at that eccentricity, not to some other solution of p >= 0 (e.g. the complementarity
    # solution, which differs on ~1000 nodes at the cavitation boundary)
    N, W, dt = cup_frame_inputs(P)
    s = Solver(P)
    for k in range(12):
        before = s.state
        r = s.step(load=N[k], omega=W[k], dt=dt)
    prob = StepProblem(P, s.grid, before.wear_depth, before.rho_h, before.eccentricity, W[11], dt)
    again = solve_pressure(prob, r.eccentricity, r.pressure, History())
    assert len(again.history.pressure) <= 2
    assert again.history.pressure[-1] <= P.tol_p
    p_t = again.state.p_t
    assert np.sum(np.abs(p_t - r.total_pressure)) <= 10 * P.tol_p * np.sum(p_t)
    assert np.linalg.norm(prob.load(again.state) - N[11]) <= 2 * P.tol_N * np.linalg.norm(N[11])


def test_fallback_gives_the_same_answers(monkeypatch) -> None:
    _, joint = _run(10)
    monkeypatch.setattr(coupled, 'JOINT_ITERATIONS', 1)
    _, nested = _run(10)
    for a, b in zip(joint, nested, strict=True):
        assert np.linalg.norm(a.eccentricity - b.eccentricity) <= 1e-3 * np.linalg.norm(
            b.eccentricity
        )
        assert a.p_max == pytest.approx(b.p_max, rel=1e-2)
    # the failed joint attempt is counted in the history of the fallback
    assert all(r.linear_solves > r.factorizations or r.factorizations > 1 for r in nested)
    assert sum(r.factorizations for r in joint) < sum(r.factorizations for r in nested)


def test_pressure_predictor_saves_updates() -> None:
    # a state whose pressure rate is zeroed starts from the last pressure instead
    _, results = _run(21)
    predicted = sum(r.linear_solves for r in results[6:])
    N, W, dt = cup_frame_inputs(P)
    cold = Solver(P)
    for k in range(6):
        cold.step(load=N[k], omega=W[k], dt=dt)
    updates = 0
    for k in range(6, 21):
        st = cold.state
        cold.restore(st.__class__(**{**vars(st), 'pressure_rate': np.zeros_like(st.pressure)}))
        updates += cold.step(load=N[k], omega=W[k], dt=dt).linear_solves
    assert predicted < updates
