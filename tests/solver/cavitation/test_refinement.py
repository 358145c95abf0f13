"""Dyadic refinement about points and the conservative remap between two grids."""

from __future__ import annotations

import numpy as np
import pytest

from solver import ParameterError
from solver.cavitation.refinement import control_bounds, dyadic, remap


def test_the_spacing_halves_a_level_towards_each_point_and_is_the_coarse_one_far_away() -> None:
    length, coarse, levels = 40e-3, 41, 5
    points = np.array([11.3e-3, 27.05e-3])
    x = dyadic(length, coarse, levels, points, reach=4)
    dx = np.diff(x)
    H = length / (coarse - 1)
    assert x[0] == 0.0 and x[-1] == length and np.all(dx > 0)
    # every spacing is the coarse one over a power of two, the finest at the points
    k = np.log2(H / dx)
    assert np.allclose(k, np.round(k)) and k.min() == pytest.approx(0.0)
    for at in points:
        i = int(np.searchsorted(x, at)) - 1
        assert dx[i] == pytest.approx(H / 2**levels)
    # neighbouring cells differ by a factor of two at most (a balanced tree)
    assert np.all(np.abs(np.diff(np.round(k))) <= 1)
    # far from the points nothing is split, and no points leave the even grid
    assert dx[0] == pytest.approx(H) and dx[-1] == pytest.approx(H)
    assert np.array_equal(dyadic(length, coarse, 0, points), np.linspace(0.0, length, coarse))
    # a wider reach refines more cells of every level
    assert len(dyadic(length, coarse, levels, points, reach=8)) > len(x)


def test_the_remap_keeps_the_integral_and_a_constant_and_undoes_nothing() -> None:
    rng = np.random.default_rng(7)
    length = 1.0
    a = np.sort(np.concatenate([[0.0, length], rng.uniform(0, length, 50)]))
    b = dyadic(length, 21, 4, np.array([0.31, 0.77]))
    c = rng.uniform(0.5, 2.0, a.size)
    w_a, w_b = np.diff(control_bounds(a)), np.diff(control_bounds(b))
    to_b = remap(a, c, b)
    assert np.sum(w_b * to_b) == pytest.approx(np.sum(w_a * c), rel=1e-14)
    assert np.allclose(remap(a, np.full(a.size, 3.5), b), 3.5, rtol=1e-13)
    assert np.allclose(remap(a, c, a), c, rtol=1e-12)
    # coarsening averages: every value within the range of those it came from
    assert to_b.min() >= c.min() - 1e-12 and to_b.max() <= c.max() + 1e-12


def test_bad_grids_are_refused_by_name() -> None:
    with pytest.raises(ParameterError, match='dyadic grid'):
        dyadic(1.0, 2, 3, np.array([0.5]))
    with pytest.raises(ParameterError, match='dyadic grid'):
        dyadic(1.0, 11, 2, np.array([0.5]), reach=1)
    with pytest.raises(ParameterError, match='must be finite'):
        dyadic(1.0, 11, 2, np.array([np.nan]))
    with pytest.raises(ParameterError, match='not the same interval'):
        remap(np.linspace(0, 1, 5), np.ones(5), np.linspace(0, 2, 5))
    with pytest.raises(ParameterError, match='not the same interval'):
        remap(np.linspace(0, 1, 5), np.ones(5), np.linspace(0, 1 + 1e-9, 5))
    with pytest.raises(ParameterError, match='3 values for 5 nodes'):
        remap(np.linspace(0, 1, 5), np.ones(3), np.linspace(0, 1, 7))
