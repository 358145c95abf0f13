"""The finite volumes of the Reynolds equation on uniform and graded grids: the uniform grid
as the special case, and a manufactured solution converging at second order."""

from __future__ import annotations

from collections.abc import Callable
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from solver import Parameters
from solver.film import Coefficients
from solver.grid import Grid, graded_nodes, make_grid
from solver.newton import StepProblem
from solver.reynolds import jacobian_data, residual

Field = Callable[[Any, Any], Any]


def test_explicit_even_nodes_give_the_uniform_operator_to_round_off() -> None:
    P = Parameters(n_theta=15, n_phi=17)
    even = make_grid(15, 17, np.linspace(0.0, np.pi, 15), np.linspace(0.0, np.pi, 17))
    ref = make_grid(15, 17)
    assert ref.uniform
    rng = np.random.default_rng(1)
    p = np.zeros(ref.shape)
    p[1:-1, 1:-1] = 2e6 * rng.random((13, 15))
    answers = []
    for g in (ref, even):
        prob = StepProblem(
            P,
            g,
            np.zeros(g.shape),
            850 * 1e-4 * np.ones(g.shape),
            np.zeros(3),
            np.array([0.3, -0.5, 2.0]),
            0.01,
        )
        st = prob.evaluate(p, np.array([0.05, 1.05, 0.1]))
        answers.append((prob.residual(p, st), jacobian_data(g, prob.R, prob.dt, st, p)))
    (r0, j0), (r1, j1) = answers
    assert np.abs(r1 - r0).max() <= 1e-12 * np.abs(r0).max()
    assert np.abs(j1 - j0).max() <= 1e-12 * np.abs(j0).max()


# a manufactured problem: smooth p and coefficient fields on the cup
def _p(t: Any, f: Any) -> Any:
    return np.sin(t) ** 2 * np.sin(f) ** 2 * (1.0 + 0.5 * np.cos(t) + 0.3 * np.sin(2.0 * f))


def _f(t: Any, f: Any) -> Any:
    return 1.0 + 0.4 * np.cos(t - 0.3) * np.sin(f + 0.2)


def _u_theta(t: Any, f: Any) -> Any:
    return 0.7 * np.sin(t) * np.cos(f)


def _u_phi(t: Any, f: Any) -> Any:
    return np.cos(2.0 * t) * np.sin(f)


def _u_t(t: Any, f: Any) -> Any:
    return 1.0 + 0.1 * np.sin(t)


def _u_t_prev(t: Any, f: Any) -> Any:
    return _u_t(t, f) - 0.05 * np.cos(f)


_H = 1e-3


def _d(F: Field, axis: int) -> Field:
    """Fourth-order central difference of F in theta (axis 0) or phi (axis 1)."""

    def derivative(t: Any, f: Any) -> Any:
        s = [(t + k * _H, f) if axis == 0 else (t, f + k * _H) for k in (2, 1, -1, -2)]
        a, b, c, d = (F(*x) for x in s)
        return (-a + 8.0 * b - 8.0 * c + d) / (12.0 * _H)

    return derivative


def _exact(t: Any, f: Any, R: float, dt: float) -> Any:
    """The continuous operator of (27) that the rows discretise, at (t, f)."""
    flux_t = lambda a, b: np.sin(a) * _f(a, b) * _d(_p, 0)(a, b)
    flux_f = lambda a, b: _f(a, b) * _d(_p, 1)(a, b)
    s = np.sin(t)
    div = _d(_u_theta, 0)(t, f) + _d(_u_phi, 1)(t, f)
    squeeze = R * s * (_u_t(t, f) - _u_t_prev(t, f)) / dt
    return s * _d(flux_t, 0)(t, f) + _d(flux_f, 1)(t, f) - R * s * (div + squeeze)


def _error(g: Grid, R: float = 1.0, dt: float = 1.0) -> float:
    T, F = np.meshgrid(g.theta, g.phi, indexing='ij')
    coeffs = Coefficients(_f(T, F), _u_theta(T, F), _u_phi(T, F), _u_t(T, F))
    state: Any = SimpleNamespace(coeffs=coeffs)
    discrete = residual(g, R, dt, state, _p(T, F), _u_t_prev(T, F))
    exact = _exact(T, F, R, dt)[1:-1, 1:-1].ravel()
    return float(np.abs(discrete - exact).max())


@pytest.mark.parametrize('grading', [1.0, 3.0])
def test_a_manufactured_solution_converges_at_second_order(grading: float) -> None:
    errors = []
    for n in (21, 41, 81):
        theta = graded_nodes(n, grading, 0.6, 1.8)
        phi = graded_nodes(n, grading, 1.0, 2.6)
        errors.append(_error(make_grid(n, n, theta, phi)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 1.8) & (orders < 2.3)), (errors, orders)
