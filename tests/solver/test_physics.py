"""Symmetry, grid convergence and wear of the MEHL model."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from solver import Parameters, Solver
from solver.closed_form import dry_eccentricity
from solver.film import geometric_gap
from solver.gait import cup_frame_inputs
from solver.grid import make_grid
from solver.reynolds import load


@pytest.mark.parametrize('grading', [1.0, 3.0])
def test_load_in_xy_plane_with_omega_about_z_is_symmetric_in_theta(grading: float) -> None:
    # a graded grid whose theta band is symmetric about the equator keeps the symmetry
    P = Parameters(n_theta=21, n_phi=25, grid_grading=grading, band_theta_lo=0.6)
    s = Solver(P.replace(band_theta_hi=np.pi - 0.6))
    for k in range(4):
        r = s.step(load=[300.0, 1200.0 + 100 * k, 0.0], omega=[0.0, 0.0, 2.0], dt=0.02)
    scale = r.p_max
    assert scale > 1e6
    assert np.abs(r.total_pressure - r.total_pressure[::-1, :]).max() < 1e-6 * scale
    assert np.abs(r.film - r.film[::-1, :]).max() < 1e-6 * r.film.max()
    assert abs(r.eccentricity[2]) < 1e-8
    # and the sliding breaks the symmetry in phi
    assert np.abs(r.total_pressure - r.total_pressure[:, ::-1]).max() > 1e-3 * scale


def _forward(n_nodes: int) -> tuple[float, float, float]:
    """p_max, |load| and wear volume of one prescribed-eccentricity step (full film)."""
    s = Solver(Parameters(n_theta=n_nodes, n_phi=n_nodes))
    r = s.step(eccentricity=[0.2, 0.8, 0.1], omega=[0.5, 0.3, 2.0], dt=0.01)
    assert r.full_film
    return r.p_max, float(np.linalg.norm(r.load)), r.wear_volume


def test_grid_refinement_converges() -> None:
    # (in the mixed regime p_t has a kink at the contact edge, and its nodal maximum
    # converges erratically; load and wear converge there too, see the dry-limit test)
    q = np.array([_forward(n) for n in (21, 41, 81)])
    d1, d2 = np.abs(q[1] - q[0]), np.abs(q[2] - q[1])
    order = np.log2(d1 / d2)
    assert np.all(order > 1.0), order  # observed order in h = pi / (n - 1)
    assert np.all(d2 / np.abs(q[2]) < 0.01)


def test_load_quadrature_error_of_the_dry_contact_converges() -> None:
    # the closed-form dry-contact pressure, integrated by eq. (26) on the grid
    P = Parameters()
    W = 1000.0
    n = np.array([0.0, dry_eccentricity(P, W) / P.clearance, 0.0])
    errors = []
    for nodes in (21, 41, 81, 161):
        g = make_grid(nodes, nodes)
        p_t = np.maximum(0.0, (P.boundary_layer - geometric_gap(P, g, n)) / P.k_d)
        errors.append(abs(load(g, P.cup_radius, p_t)[1] - W) / W)
    assert all(b < a for a, b in itertools.pairwise(errors)), errors
    assert errors[-1] < 2e-3


def _at_rest(P: Parameters, n: list[float]) -> Solver:
    """A solver whose previous step sat at ``n`` (no squeeze from the start)."""
    s = Solver(P)
    st = s.state
    s.restore(replace(st, eccentricity=np.array(n)))
    return s


def test_wear_is_zero_where_sliding_is_zero() -> None:
    # spin about the cup axis: the dome node (theta = phi = pi/2) does not slide (the film
    # of the separated start keeps the dome open, so its wear factor is the ring's)
    P = Parameters(n_theta=21, n_phi=21, start='separated')
    s = _at_rest(P, [0.0, 1.2, 0.0])
    r = s.step(eccentricity=[0.0, 1.2, 0.0], omega=[0.0, 3.0, 0.0], dt=0.01)
    dome = (10, 10)
    assert r.total_pressure[dome] > 1e6
    ring = r.wear_depth[8:13, 8:13].copy()
    ring[2, 2] = np.nan
    assert np.nanmin(ring) > 0.0
    # zero up to the round-off of r_hat at the dome (cos(pi/2) = 6e-17)
    assert r.wear_depth[dome] < 1e-12 * np.nanmin(ring)


def test_wear_is_monotone_and_linear_in_the_wear_factor() -> None:
    P = Parameters(n_theta=17, n_phi=17)
    N, W, dt = cup_frame_inputs(P)
    runs = {}
    for k_w in (1e-16, 2e-16):
        s = Solver(P.replace(wear_factor=k_w))
        depths, volumes = [], []
        for k in range(14):
            r = s.step(load=N[k], omega=W[k], dt=dt)
            depths.append(r.wear_depth)
            volumes.append(r.wear_volume)
        assert all(np.all(b >= a) for a, b in itertools.pairwise(depths))
        assert np.all(np.diff(volumes) >= 0) and volumes[-1] > 0
        runs[k_w] = (depths, volumes)
    d1, v1 = runs[1e-16]
    d2, v2 = runs[2e-16]
    # first step: the gap holds no wear yet, so the wear is exactly linear in k_w0
    assert np.allclose(d2[0], 2 * d1[0], rtol=1e-12, atol=0)
    # later steps: nanometres of wear barely change the gap, so nearly linear
    assert v2[-1] == pytest.approx(2 * v1[-1], rel=1e-3)


def test_zero_wear_factor_gives_no_wear() -> None:
    P = Parameters(n_theta=15, n_phi=15, wear_factor=0.0)
    N, W, dt = cup_frame_inputs(P)
    s = Solver(P)
    for k in range(10):
        r = s.step(load=N[k], omega=W[k], dt=dt)
    assert r.wear_volume == 0.0 and not np.any(r.wear_depth)
