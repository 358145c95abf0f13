"""The analytic Jacobian (32)-(36) and the bordering terms match finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from solver import Parameters
from solver.grid import graded_nodes, make_grid
from solver.newton import StepProblem
from solver.reynolds import load_derivatives, residual_d_dn


@pytest.fixture(params=['film', 'mixed', 'film-graded', 'mixed-graded'])
def case(request: pytest.FixtureRequest) -> tuple[StepProblem, np.ndarray, np.ndarray]:
    P = Parameters(n_theta=11, n_phi=13)
    if request.param.endswith('graded'):
        theta, phi = graded_nodes(11, 4.0, 0.8, 1.9), graded_nodes(13, 4.0, -0.5, 1.5)
        g = make_grid(P.n_theta, P.n_phi, theta, phi)
    else:
        g = make_grid(P.n_theta, P.n_phi)
    rng = np.random.default_rng(0)
    film = request.param.startswith('film')
    n = np.array([0.1, 0.5, -0.2]) if film else np.array([0.05, 1.1, 0.1])
    u_w = 1e-9 * rng.random(g.shape)
    prob = StepProblem(
        P,
        g,
        u_w,
        P.rho_0 * P.clearance * np.ones(g.shape),
        np.array([0.0, 0.4, 0.0]),
        np.array([0.3, -0.5, 2.0]),
        0.01,
    )
    p = np.zeros(g.shape)
    p[1:-1, 1:-1] = 1e6 * rng.random((P.n_theta - 2, P.n_phi - 2))
    st = prob.evaluate(p, n)
    assert film or np.count_nonzero(~st.film) > 0
    return prob, p, n


def test_reynolds_jacobian_matches_finite_differences(case) -> None:
    prob, p, n = case
    st = prob.evaluate(p, n)
    J = prob.jacobian(p, st).toarray()
    R0 = prob.residual(p, st)
    x = p[1:-1, 1:-1].ravel()
    J_fd = np.empty_like(J)
    for k in range(x.size):
        h = 1e-4 * max(abs(x[k]), 1.0)
        q_plus, q_minus = p.copy(), p.copy()
        q_plus[1:-1, 1:-1].flat[k] += h
        q_minus[1:-1, 1:-1].flat[k] -= h
        J_fd[:, k] = (
            prob.residual(q_plus, prob.evaluate(q_plus, n))
            - prob.residual(q_minus, prob.evaluate(q_minus, n))
        ) / (2 * h)
    scale = np.abs(J_fd).max()
    assert np.abs(J - J_fd).max() < 1e-6 * scale
    assert np.abs(R0).max() > 0  # a non-trivial state


def test_eccentricity_derivatives_match_finite_differences(case) -> None:
    prob, p, n = case
    st = prob.evaluate(p, n)
    dR_dn = residual_d_dn(prob.grid, prob.R, prob.dt, st, p)
    _, dN_dn = load_derivatives(prob.grid, prob.R, st)
    for k in range(3):
        h = 1e-7
        plus, minus = n.copy(), n.copy()
        plus[k] += h
        minus[k] -= h
        sp, sm = prob.evaluate(p, plus), prob.evaluate(p, minus)
        fd = (prob.residual(p, sp) - prob.residual(p, sm)) / (2 * h)
        assert np.abs(dR_dn[:, k] - fd).max() < 1e-5 * np.abs(fd).max()
        fdN = (prob.load(sp) - prob.load(sm)) / (2 * h)
        assert np.allclose(dN_dn[:, k], fdN, rtol=1e-5, atol=1e-6 * np.abs(dN_dn).max() + 1e-9)


def test_load_derivative_in_pressure_is_the_quadrature(case) -> None:
    prob, p, n = case
    st = prob.evaluate(p, n)
    dN_dp, _ = load_derivatives(prob.grid, prob.R, st)
    k = int(np.argmax(st.film[1:-1, 1:-1].ravel()))
    q = p.copy()
    q[1:-1, 1:-1].flat[k] += 1.0
    assert np.allclose(prob.load(prob.evaluate(q, n)) - prob.load(st), dN_dp[:, k], rtol=1e-6)
