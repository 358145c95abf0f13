"""Solver behaviour: gait runs, state export/restore, failures that leave state intact."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from solver import (
    ConvergenceError,
    ParameterError,
    Parameters,
    Solver,
    SolverState,
    annual_wear_rate,
)
from solver.gait import cup_frame_inputs


def test_short_gait_run_converges_and_balances_the_load() -> None:
    P = Parameters(n_theta=21, n_phi=21, start='separated')
    N, W, dt = cup_frame_inputs(P)
    s = Solver(P)
    full_film = []
    for k in range(70):
        r = s.step(load=N[k], omega=W[k], dt=dt)
        assert r.converged
        assert np.linalg.norm(r.load - N[k]) <= P.tol_N * np.linalg.norm(N[k])
        full_film.append(r.full_film)
    # the paper's run: full film at the start while the squeeze film carries the load,
    # mixed lubrication for most of the cycle
    assert full_film[0] and sum(full_film) < 0.3 * len(full_film)
    assert r.h_min == pytest.approx(P.boundary_layer)
    # at most nanometres of wear per cycle; the annual rate depends strongly on the grid
    # (docs/physics.md, "Wear"), so only its order of magnitude on this coarse grid is checked
    assert 0.0 < r.wear_depth.max() < 1e-8
    assert 0.1 < annual_wear_rate(r.wear_volume) < 100.0


@pytest.mark.parametrize('substeps', [1, 2])
def test_state_round_trip_is_bit_identical(tmp_path, substeps: int) -> None:
    # with substeps the resumed run interpolates from the checkpoint's last sample
    P = Parameters(n_theta=15, n_phi=15, substeps=substeps)
    N, W, dt = cup_frame_inputs(P)
    straight = Solver(P)
    for k in range(10):
        if k == 5:
            arrays: dict[str, Any] = straight.state.to_arrays()
            np.savez(tmp_path / 'checkpoint.npz', **arrays)
        expected = straight.step(load=N[k], omega=W[k], dt=dt)
    with np.load(tmp_path / 'checkpoint.npz') as data:
        state = SolverState.from_arrays(dict(data))
    resumed = Solver(P)
    resumed.restore(state)
    for k in range(5, 10):
        got = resumed.step(load=N[k], omega=W[k], dt=dt)
    assert np.array_equal(got.eccentricity, expected.eccentricity)
    assert np.array_equal(got.total_pressure, expected.total_pressure)
    assert np.array_equal(got.wear_depth, expected.wear_depth)
    assert got.wear_volume == expected.wear_volume


def test_checkpoint_of_an_earlier_version_still_resumes() -> None:
    # an earlier version's checkpoint, with no pressure_rate and with the factorised
    # Jacobian it kept then (ignored): the next step starts cold and converges to the same
    # answer within the tolerances
    P = Parameters(n_theta=15, n_phi=15, tol_N=1e-4)
    N, W, dt = cup_frame_inputs(P)
    straight = Solver(P)
    for k in range(5):
        straight.step(load=N[k], omega=W[k], dt=dt)
    old = {k: v for k, v in straight.state.to_arrays().items() if k != 'pressure_rate'}
    old['jacobian'] = np.ones(straight.grid.rows.size)
    expected = straight.step(load=N[5], omega=W[5], dt=dt)
    resumed = Solver(P)
    resumed.restore(SolverState.from_arrays(old))
    got = resumed.step(load=N[5], omega=W[5], dt=dt)
    assert np.linalg.norm(got.eccentricity - expected.eccentricity) <= 1e-4 * np.linalg.norm(
        expected.eccentricity
    )


def test_failed_step_leaves_the_state_exactly_as_before() -> None:
    P = Parameters(n_theta=15, n_phi=15)
    N, W, dt = cup_frame_inputs(P)
    s = Solver(P)
    for k in range(8):
        s.step(load=N[k], omega=W[k], dt=dt)
    before = s.state.to_arrays()
    s.parameters = P.replace(max_pressure_iterations=1, max_load_iterations=1)
    with pytest.raises(ConvergenceError, match=r'did not converge|no descent'):
        s.step(load=N[8] * 3.0, omega=W[8], dt=dt)
    after = s.state.to_arrays()
    assert all(np.array_equal(before[k], after[k]) for k in before)
    s.parameters = P
    r = s.step(load=N[8], omega=W[8], dt=dt)
    assert r.converged


@pytest.mark.parametrize(
    ('kwargs', 'match'),
    [
        ({'load': [1.0, 2.0], 'omega': [0, 0, 0], 'dt': 0.01}, r'load must have 3 components'),
        ({'load': [0, np.nan, 0], 'omega': [0, 0, 0], 'dt': 0.01}, r'load = \[0.0, nan, 0.0\]'),
        ({'load': [0, 1, 0], 'omega': [0, np.inf, 0], 'dt': 0.01}, r'omega = .*must be finite'),
        ({'load': [0, 1, 0], 'omega': [0, 0, 0], 'dt': 0.0}, r'dt = 0.0: must be a positive'),
        ({'load': [0, 1, 0], 'omega': [0, 0, 0], 'dt': -1.0}, r'dt = -1.0'),
        ({'omega': [0, 0, 0], 'dt': 0.01}, r'exactly one of load='),
        (
            {'load': [0, 1, 0], 'eccentricity': [0, 1, 0], 'omega': [0, 0, 0], 'dt': 0.01},
            r'exactly one',
        ),
    ],
)
def test_bad_step_input_is_rejected_and_changes_nothing(kwargs: dict, match: str) -> None:
    s = Solver(Parameters(n_theta=9, n_phi=9))
    before = s.state.to_arrays()
    with pytest.raises(ParameterError, match=match):
        s.step(**kwargs)
    assert all(np.array_equal(before[k], s.state.to_arrays()[k]) for k in before)


def test_restore_rejects_a_state_of_another_grid() -> None:
    s = Solver(Parameters(n_theta=9, n_phi=9))
    other = Solver(Parameters(n_theta=11, n_phi=11)).state
    with pytest.raises(
        ParameterError, match=r'state.pressure has shape \(11, 11\), grid is \(9, 9\)'
    ):
        s.restore(other)


def test_coupled_and_reference_algorithms_agree() -> None:
    # tight load tolerance: at the paper's 1e-2 the trapped-film pockets of the mixed regime
    # make the wear of the reference scheme depend on where its inner loop stops
    P = Parameters(n_theta=17, n_phi=17, tol_N=1e-4)
    N, W, dt = cup_frame_inputs(P)
    runs = {}
    for algorithm in ('coupled', 'reference'):
        s = Solver(P.replace(algorithm=algorithm))
        runs[algorithm] = [s.step(load=N[k], omega=W[k], dt=dt) for k in range(20)]
    solves = {a: sum(r.linear_solves for r in rs) for a, rs in runs.items()}
    for a, b in zip(runs['coupled'], runs['reference'], strict=False):
        assert np.linalg.norm(a.eccentricity - b.eccentricity) <= 1e-3 * np.linalg.norm(
            b.eccentricity
        )
        assert a.p_max == pytest.approx(b.p_max, rel=0.01)
        assert a.h_min == pytest.approx(b.h_min, rel=0.02)
    assert runs['coupled'][-1].wear_volume == pytest.approx(
        runs['reference'][-1].wear_volume, rel=0.01
    )
    assert solves['coupled'] < solves['reference'] / 2


def test_from_rest_the_first_cycle_is_mixed_and_wears_more_than_the_next() -> None:
    P = Parameters(n_theta=21, n_phi=21)
    assert P.start == 'dry'
    N, W, dt = cup_frame_inputs(P, cycles=2)
    s = Solver(P)
    results = [s.step(load=N[k], omega=W[k], dt=dt) for k in range(140)]
    first, second = results[:70], results[70:]
    # the drained film: contact from the first step on, and the load is carried
    assert not first[0].full_film and first[0].h_min == pytest.approx(P.boundary_layer)
    assert all(
        np.linalg.norm(r.load - N[k]) <= P.tol_N * np.linalg.norm(N[k])
        for k, r in enumerate(results)
    )
    # walking on rebuilds a film: the second cycle wears less than the first from rest
    w1 = sum(r.wear_volume_increment for r in first)
    w2 = sum(r.wear_volume_increment for r in second)
    assert 0.0 < w2 < 0.6 * w1
