"""The plateau case with a swinging contact and reciprocating sliding, on even nodes and on
nodes refined about the moving edges."""

from __future__ import annotations

import numpy as np
import pytest

from solver import ConvergenceError, ParameterError, Parameters
from solver.cavitation.plateau import Cut, Plateau
from solver.cavitation.plateau import march as steady_march
from solver.cavitation.refinement import control_bounds
from solver.cavitation.swing import Swing, even, march, refined

CASE = Plateau(Parameters(), e=1.2, U=1e-3)
HARMONIC = Plateau(Parameters(), e=1.2, U=1e-3, faces='harmonic')


def test_without_motion_it_is_the_plateau_march() -> None:
    """A swing of no amplitude over an endless period slides at the case's U throughout:
    the same steps as :func:`solver.cavitation.plateau.march`."""
    steady = steady_march(CASE, 201, 0.01, 12)
    rec = march(CASE, Swing(A=0.0, T=1e12), even(CASE, 201), 0.01, 12)
    assert rec.fluid_steps[-1] == pytest.approx(steady.fluid, rel=1e-6)
    assert rec.nodes == 201


def test_the_balance_takes_the_upwind_side_of_the_sliding_both_ways() -> None:
    """The Jacobians of the mass balance in p and r against central differences, with the
    sliding towards larger x and towards smaller x, on uneven nodes, both face rules."""
    rng = np.random.default_rng(3)
    P = CASE.P
    L = np.pi * P.cup_radius
    x = np.sort(np.concatenate([[0.0, L], rng.uniform(0.0, L, 20)]))
    hg = CASE.gap(x)
    m = x.size - 2
    switch = np.maximum((P.boundary_layer - hg[1:-1]) / P.k_d, 0.0)
    before = rng.uniform(1e-6, 2e-6, m)
    p, r = rng.uniform(0.0, 2e5, m), rng.uniform(0.0, 1.0, m)
    for case, U in ((CASE, 1e-3), (CASE, -1e-3), (HARMONIC, 1e-3), (HARMONIC, -1e-3)):
        cut = Cut(case, U, 0.01, np.diff(x), np.diff(control_bounds(x)), hg, switch, before)
        _, Jp, Jr = cut.balance(p, r)
        for J, d, of_p in ((Jp, 1.0, True), (Jr, 1e-6, False)):
            numeric = np.empty((m, m))
            for j in range(m):
                e = np.zeros(m)
                e[j] = d
                up = cut.balance(p + e, r) if of_p else cut.balance(p, r + e)
                down = cut.balance(p - e, r) if of_p else cut.balance(p, r - e)
                numeric[:, j] = (up[0] - down[0]) / (2.0 * d)
            scale = np.max(np.abs(numeric))
            assert np.max(np.abs(J.toarray() - numeric)) < 1e-6 * scale


def test_nodes_refined_about_the_moving_edges_give_the_even_grid_of_their_finest_spacing() -> None:
    """51 coarse nodes (880 um) refined three levels about the edges, made again each step
    with the content remapped, carry the fluid's load of 401 even nodes (110 um) over a whole
    swing, both strokes, with 153 nodes; the fluid each step changes by what the ends let in,
    to round-off."""
    swing = Swing()
    fine = march(CASE, swing, even(CASE, 401), 0.01, 40)
    local = march(CASE, swing, refined(CASE, swing, 51, 3, reach=8), 0.01, 40)
    assert local.nodes < 0.4 * fine.nodes
    assert local.fluid == pytest.approx(fine.fluid, rel=1e-3)
    assert np.allclose(local.fluid_steps, fine.fluid_steps, rtol=0.02, atol=5.0)
    # the second stroke (sliding back) carries fluid too, less than the first
    assert 0 < np.mean(local.fluid_steps[20:]) < np.mean(local.fluid_steps[:20])
    content = CASE.P.clearance * np.pi * CASE.P.cup_radius
    assert local.remap_error < 1e-12 * content
    tol, m_scale = 1e-10, 0.5 * CASE.U * CASE.P.clearance  # the steps' Newton tolerance
    assert local.fluid_error < local.nodes * tol * m_scale * 0.01
    # the unrefined coarse grid misses most of it
    coarse = march(CASE, swing, even(CASE, 51), 0.01, 40)
    assert coarse.fluid < 0.3 * fine.fluid


def test_a_step_that_stalls_is_taken_in_halves() -> None:
    """Six Newton updates are too few for some steps of the first strokes: they are taken
    again as two half steps, and the march ends where the full steps end, to the time
    error of the halved steps."""
    swing = Swing()
    full = march(CASE, swing, even(CASE, 101), 0.01, 12)
    halved = march(CASE, swing, even(CASE, 101), 0.01, 12, max_iterations=6)
    assert full.retries == 0 < halved.retries
    assert halved.fluid == pytest.approx(full.fluid, rel=0.01)
    assert halved.fluid_steps.shape == (12,)
    with pytest.raises(ConvergenceError):
        march(CASE, swing, even(CASE, 101), 0.01, 12, max_iterations=1)


def test_bad_motions_are_refused_by_name() -> None:
    with pytest.raises(ParameterError, match='swing A'):
        Swing(A=-1e-3)
    with pytest.raises(ParameterError, match='swinging march'):
        march(CASE, Swing(), even(CASE, 51), 0.01, 0)
    with pytest.raises(ParameterError, match='must ascend'):
        march(CASE, Swing(), lambda t: np.array([0.0, 1.0, 0.5, 2.0, 3.0]), 0.01, 1)
