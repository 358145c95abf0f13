"""The Fischer-Burmeister function and its semismooth Newton method."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from solver.cavitation.fbns import CORNER, fischer_burmeister, solve
from solver.errors import ConvergenceError


def test_phi_vanishes_exactly_on_complementarity() -> None:
    a = np.array([0.0, 2.0, 0.0, 1.0, -1.0, 0.5])
    b = np.array([3.0, 0.0, 0.0, 1.0, 0.0, -0.5])
    phi, _, _ = fischer_burmeister(a, b)
    assert np.array_equal(phi[:3] == 0.0, [True, True, True])
    assert np.all(phi[3:] != 0.0)  # both positive, or one negative


def test_partials_are_the_derivatives_away_from_the_corner() -> None:
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=50), rng.normal(size=50)
    _, da, db = fischer_burmeister(a, b)
    e = 1e-7
    assert da == pytest.approx(
        (fischer_burmeister(a + e, b)[0] - fischer_burmeister(a - e, b)[0]) / (2 * e), abs=1e-6
    )
    assert db == pytest.approx(
        (fischer_burmeister(a, b + e)[0] - fischer_burmeister(a, b - e)[0]) / (2 * e), abs=1e-6
    )
    _, da0, db0 = fischer_burmeister(np.zeros(1), np.zeros(1))
    assert da0[0] == db0[0] == CORNER


def test_an_obstacle_problem_is_solved_with_its_contact_set() -> None:
    # -p'' = f on (0, 1), p >= 0, with a slack r = -p'' - f >= 0 where p = 0: the balance
    # is A p - f - r = 0. f < 0 in the middle pulls p to the obstacle there.
    n = 99
    x = np.linspace(0, 1, n + 2)[1:-1]
    dx = x[1] - x[0]
    A = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n), format='csc') / dx**2
    f = np.where(np.abs(x - 0.5) < 0.2, -20.0, 10.0)
    I = sp.identity(n, format='csc')

    def balance(p, r):
        return A @ p - f - r, A, -I

    sol = solve(balance, np.zeros(n), np.zeros(n), 1.0, 1.0, tol=1e-11)
    p, r = sol.p, sol.r
    assert np.all(p >= -1e-12) and np.all(r >= -1e-12) and np.max(np.abs(p * r)) <= 1e-10
    assert np.max(np.abs(A @ p - f - r)) <= 1e-9
    assert np.all(p[np.abs(x - 0.5) < 0.1] <= 1e-12)  # on the obstacle in the middle
    assert np.all(p[np.abs(x - 0.5) > 0.3] > 0)  # off it near the ends
    assert len(sol.history.residual) < 30


def test_an_unsolvable_balance_is_reported() -> None:
    n = 3
    I = sp.identity(n, format='csc')

    def balance(p, r):  # p + r = -1 has no solution with p, r >= 0
        return p + r + 1.0, I, I

    with pytest.raises(ConvergenceError, match='Fischer-Burmeister Newton'):
        solve(balance, np.ones(n), np.ones(n), 1.0, 1.0, max_iterations=20)
