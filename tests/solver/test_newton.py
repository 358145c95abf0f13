"""Safeguards of the Newton updates (solver/newton.py)."""

from __future__ import annotations

import numpy as np

from solver import Parameters
from solver.film import geometric_gap
from solver.grid import make_grid
from solver.newton import StepProblem


def _problem(P: Parameters) -> StepProblem:
    g = make_grid(P.n_theta, P.n_phi)
    zero = np.zeros(g.shape)
    return StepProblem(P, g, zero, zero, np.zeros(3), np.zeros(3), 0.01)


def test_a_contact_node_moves_at_most_to_its_switch_point() -> None:
    P = Parameters(n_theta=11, n_phi=11)
    prob = _problem(P)
    n = np.array([0.0, 1.0 + 2 * P.boundary_layer / P.clearance, 0.0])  # dome in contact
    p = np.full(prob.grid.shape, P.p_0)
    st = prob.evaluate(p, n)
    I = (slice(1, -1), slice(1, -1))
    contact = ~st.film[I]
    assert contact.any()
    far = np.full(contact.size, 0.5 * P.pressure_cap)  # a Newton step far past the switch
    out = prob.with_interior(p, far, st)[I]
    assert np.allclose(out[contact], st.p_t[I][contact], rtol=1e-8)
    assert np.all(out[~contact] == 0.5 * P.pressure_cap)
    # moving the head further in raises the switch point: the new one bounds the node
    n_new = n * 1.01
    out_new = prob.with_interior(p, far, st, n_new)[I]
    opens = (P.boundary_layer - geometric_gap(P, prob.grid, n_new)[I]) / P.k_d
    assert np.allclose(out_new[contact], opens[contact], rtol=1e-8)
    assert np.all(out_new[contact] > out[contact])
    # the film opens there: the node is no longer in contact at the new eccentricity
    assert np.all(prob.evaluate(prob.with_interior(p, far, st, n_new), n_new).film[I][contact])


def test_projection_keeps_cavitation_and_the_pressure_cap() -> None:
    P = Parameters(n_theta=9, n_phi=9)
    prob = _problem(P)
    p = np.full(prob.grid.shape, P.p_0)
    values = np.linspace(-1e6, 2 * P.pressure_cap, prob.grid.n_unknowns)
    out = prob.with_interior(p, values)
    assert out[1:-1, 1:-1].min() == 0.0 and out[1:-1, 1:-1].max() == P.pressure_cap
    assert np.array_equal(out[0], p[0]) and np.array_equal(out[:, -1], p[:, -1])
