"""The grid: uniform and graded node sets, their widths and quadrature, bad node sets."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from solver import ParameterError, Parameters, Solver
from solver.grid import graded_nodes, make_grid


def test_graded_nodes_crowd_into_the_band_and_vary_smoothly() -> None:
    x = graded_nodes(81, 3.0, 0.9, 2.3)
    assert x[0] == 0.0 and x[-1] == np.pi and np.all(np.diff(x) > 0)
    d = np.diff(x)
    mid = 0.5 * (x[1:] + x[:-1])
    inside, outside = d[(mid > 1.4) & (mid < 1.8)], d[(mid < 0.1) | (mid > 3.05)]
    assert outside.min() / inside.max() == pytest.approx(3.0, rel=0.05)
    # neighbouring spacings differ by O(h): the mapping is smooth, so the jump halves with h
    spacings = [np.diff(graded_nodes(m, 3.0, 1.2, 1.9)) for m in (41, 81, 161)]
    jumps = [np.abs(np.diff(d) / d[:-1]).max() for d in spacings]
    assert jumps[0] / jumps[1] == pytest.approx(2.0, rel=0.1)
    assert jumps[1] / jumps[2] == pytest.approx(2.0, rel=0.1)
    assert np.array_equal(graded_nodes(21, 1.0, 0.8, 2.0), np.linspace(0.0, np.pi, 21))


def test_the_quadrature_of_a_graded_grid_integrates_the_hemisphere() -> None:
    for theta, phi in (
        (None, None),
        (graded_nodes(61, 4.0, 0.5, 1.5), graded_nodes(61, 2.0, 1, 3)),
    ):
        g = make_grid(61, 61, theta, phi)
        area = np.sum(g.sin_theta * g.weights)  # the unit hemisphere, 2 pi
        assert area == pytest.approx(2.0 * np.pi, rel=1e-3)
        # the widths tile [0, pi] in both directions
        assert g.theta_cell_width.sum() == pytest.approx(np.pi, rel=1e-14)
        assert g.phi_cell_width.sum() == pytest.approx(np.pi, rel=1e-14)


def test_the_uniform_grid_is_stored_with_one_spacing() -> None:
    g = make_grid(21, 31)
    assert g.uniform
    assert np.all(g.theta_face_width == g.d_theta) and np.all(g.phi_cell_width[1:-1] == g.d_phi)
    graded = make_grid(21, 31, graded_nodes(21, 2.0, 0.5, 1.5), None)
    assert not graded.uniform


@pytest.mark.parametrize(
    ('theta', 'match'),
    [
        (np.linspace(0.0, 3.0, 11), 'run from 0 to pi'),
        (np.r_[0.0, 0.5, 0.4, np.linspace(1.0, np.pi, 8)], 'node 2 is not above node 1'),
        (np.linspace(0.0, np.pi, 4), 'at least 5 angles'),
        (np.linspace(0.0, np.pi, 12), '12 nodes given for a grid of 11'),
    ],
)
def test_bad_node_sets_are_refused(theta: np.ndarray, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        make_grid(11, 11, theta, None)


def test_the_solver_builds_the_grid_its_parameters_name() -> None:
    P = Parameters(n_theta=21, n_phi=25, grid_grading=3.0)
    g = Solver(P).grid
    assert g.shape == (21, 25) and not g.uniform
    assert np.array_equal(g.theta, graded_nodes(21, 3.0, P.band_theta_lo, P.band_theta_hi))
    assert P.grid_description.startswith('21 x 25 graded 3 (band theta 0.2-2')
    assert Parameters(n_theta=21, n_phi=21).grid_description == '21 x 21 uniform'


@pytest.mark.parametrize(
    ('changes', 'match'),
    [
        ({'grid_grading': 0.5}, r'grid_grading = 0.5: must lie in \[1, 20\]'),
        ({'grid_grading': float('nan')}, 'grid_grading = nan: must be finite'),
        ({'band_theta_lo': 2.5}, 'band_theta_hi = 2.0: must be above band_theta_lo = 2.5'),
        ({'band_phi_lo': 3.5, 'band_phi_hi': 4.0}, r'band_phi_lo = 3.5: the band \[3.5, 4.0\]'),
    ],
)
def test_bad_grid_parameters_name_the_field(changes: dict[str, Any], match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        Parameters(**changes)
