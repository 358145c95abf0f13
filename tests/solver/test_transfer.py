"""A solver state carried from one grid to another."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from solver import ParameterError, Parameters, Solver
from solver.gait import cup_frame_inputs
from solver.grid import graded_nodes, make_grid
from solver.periodic import Gait, PeriodicState, periodic
from solver.solver import grid_for
from solver.transfer import FIELDS, interpolate, transfer

TIGHT: dict[str, Any] = {'tol_N': 1e-4, 'tol_p': 1e-6}


def _smooth(theta: np.ndarray, phi: np.ndarray) -> np.ndarray:
    T, P = np.meshgrid(theta, phi, indexing='ij')
    return np.sin(T) ** 2 * np.cos(P) + np.exp(np.cos(T) * np.sin(2 * P))


def test_the_interpolation_is_second_order_onto_a_graded_grid() -> None:
    target = make_grid(49, 49, graded_nodes(49, 2.0, 1.0, 2.0), graded_nodes(49, 2.0, 1.0, 2.0))
    exact = _smooth(target.theta, target.phi)
    errors = []
    for n in (17, 33, 65):
        g = make_grid(n, n)
        e = interpolate(_smooth(g.theta, g.phi), g, target) - exact
        errors.append(np.sqrt(np.mean(e * e)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 1.8) & (orders < 2.3)), orders


def test_on_its_own_grid_a_state_is_unchanged() -> None:
    P = Parameters(n_theta=13, n_phi=13, substeps=2, time_scheme='bdf2')
    s = Solver(P)
    N, W, dt = cup_frame_inputs(P)
    for k in range(3):
        s.step(load=N[k], omega=W[k], dt=dt)
    state = s.state
    assert state.has_history
    same = transfer(state, s.grid, s.grid)
    for name in FIELDS:
        assert np.array_equal(getattr(same, name), getattr(state, name)), name
    assert np.array_equal(same.eccentricity, state.eccentricity)
    assert same.last_dt == state.last_dt and same.time_scheme == 'bdf2'


def test_a_transferred_state_keeps_the_rim_and_the_bounds_a_state_can_hold() -> None:
    P = Parameters(n_theta=13, n_phi=13, substeps=2)
    s = Solver(P)
    N, W, dt = cup_frame_inputs(P)
    s.step(load=N[0], omega=W[0], dt=dt)
    fine = Parameters(n_theta=21, n_phi=21, grid_grading=2.0)
    out = transfer(s.state, s.grid, grid_for(fine))
    assert out.pressure.shape == out.rho_h.shape == (21, 21)
    assert np.all(out.pressure >= 0.0) and np.all(out.rho_h > 0.0)
    rim = np.ones((21, 21), dtype=bool)
    rim[1:-1, 1:-1] = False
    assert np.allclose(out.pressure[rim], s.state.pressure[0, 0])
    # a solver on the fine grid takes it; one on the coarse grid refuses it
    Solver(fine).restore(out)
    with pytest.raises(ParameterError, match='grid is'):
        s.restore(out)


def test_a_field_off_the_source_grid_is_refused() -> None:
    g, h = make_grid(9, 9), make_grid(13, 13)
    with pytest.raises(ParameterError, match=r'shape \(13, 13\) is not on the source grid'):
        interpolate(np.zeros((13, 13)), g, h)


def test_a_start_from_a_coarser_periodic_state_settles_on_the_same_wear_in_fewer_cycles() -> None:
    def level(n: int) -> tuple[Parameters, Gait]:
        P = Parameters(n_theta=n, n_phi=n, substeps=2, time_scheme='bdf2', **TIGHT)
        N, W, dt = cup_frame_inputs(P)
        return P, Gait(N, W, dt, np.zeros(3))

    Pc, gc = level(13)
    coarse = periodic(Pc, gc, tol=1e-4, max_cycles=30)
    P, gait = level(21)
    from_rest = periodic(P, gait, tol=1e-4, max_cycles=30)
    start = transfer(coarse.state, grid_for(Pc), grid_for(P))
    sequenced = periodic(P, gait, tol=1e-4, max_cycles=30, start=start)
    assert coarse.converged and from_rest.converged and sequenced.converged
    # the fixed point is the fine grid's, not the coarse one's
    assert abs(coarse.cycle_wear / from_rest.cycle_wear - 1) > 0.2
    assert sequenced.cycle_wear == pytest.approx(from_rest.cycle_wear, rel=1e-3)
    # it gets there sooner (both then play the cycles the stop test needs to see no trend)

    def error(found: PeriodicState) -> np.ndarray:
        return np.abs(np.asarray(found.wear[:3]) / found.cycle_wear - 1)

    assert np.all(error(sequenced) < error(from_rest))
    assert next(k for k, e in enumerate(error(sequenced)) if e <= 1e-2) < next(
        k for k, e in enumerate(error(from_rest)) if e <= 1e-2
    )


def test_a_mass_conserving_state_carries_its_cavity_onto_the_finer_grid() -> None:
    coarse = Parameters(n_theta=13, n_phi=13, cavitation='jfo')
    fine = Parameters(n_theta=17, n_phi=17, cavitation='jfo')
    N, W, dt = cup_frame_inputs(coarse)
    s = Solver(coarse)
    for k in range(3):
        s.step(load=N[k], omega=W[k], dt=dt)
    assert np.max(s.state.cavity) > 0.1
    moved = transfer(s.state, s.grid, grid_for(fine))
    assert moved.cavity.shape == (17, 17)
    assert np.all((moved.cavity >= 0.0) & (moved.cavity <= 1.0)) and np.max(moved.cavity) > 0.1
    t = Solver(fine)
    t.restore(moved)
    r = t.step(load=N[3], omega=W[3], dt=dt)
    assert r.converged and r.film_fraction.shape == (17, 17)
