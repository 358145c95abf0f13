"""The compiled node loops evaluate the model's equations: (5)-(12), (18)-(25)."""

from __future__ import annotations

import numpy as np

from solver import Parameters
from solver.film import Kinematics, geometric_gap, local_state
from solver.fluid import density, viscosity
from solver.grid import make_grid


def test_local_state_is_the_model_written_as_array_expressions() -> None:
    P = Parameters(n_theta=15, n_phi=17)
    g = make_grid(P.n_theta, P.n_phi)
    rng = np.random.default_rng(3)
    p = np.zeros(g.shape)
    p[1:-1, 1:-1] = 3e6 * rng.random((P.n_theta - 2, P.n_phi - 2))
    u_w = 1e-8 * rng.random(g.shape)
    kin = Kinematics(
        np.array([0.1, 1.05, -0.1]), np.array([0.1, 1.0, -0.05]), np.array([0.3, -1.0, 2.0]), 0.02
    )
    st = local_state(P, g, p, u_w, kin)
    c, R, Db = P.clearance, P.cup_radius, P.boundary_layer
    h0 = geometric_gap(P, g, kin.n) + P.k_d * p + u_w
    film = h0 > Db
    assert 0 < np.count_nonzero(~film) < film.size  # both regimes are evaluated
    h = np.where(film, h0, Db)
    # surface velocity (21)-(24): 1/2 [e_dot - w x e + (R - h) w x r_hat], tangential parts
    a = c * (kin.n - kin.n_prev) / kin.dt - np.cross(kin.omega, c * kin.n)
    v = 0.5 * (a[:, None, None] + (R - h) * np.cross(kin.omega, g.r_hat, axisb=0, axisc=0))
    U_t, U_p = np.sum(v * g.e_theta, axis=0), np.sum(v * g.e_phi, axis=0)
    rho = density(P, p)[0]
    mu = viscosity(P, 2.0 * np.hypot(U_t, U_p) / h, p)[0]
    expected = {
        'h0': h0,
        'h': h,
        'p_c': np.where(film, 0.0, (Db - h0) / P.k_d),
        'v_sl': 2.0 * np.hypot(U_t, U_p),
    }
    for name, value in expected.items():
        np.testing.assert_allclose(getattr(st, name), value, rtol=1e-12, atol=1e-20, err_msg=name)
    np.testing.assert_array_equal(st.film, film)
    np.testing.assert_allclose(st.p_t, p + st.p_c, rtol=1e-14)
    coeffs = (rho * h**3 / (12.0 * mu), g.sin_theta * rho * h * U_t, rho * h * U_p, rho * h)
    for name, got, want in zip(st.coeffs._fields, st.coeffs, coeffs, strict=True):
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-30, err_msg=name)


def test_derivatives_in_pressure_match_finite_differences_node_by_node() -> None:
    P = Parameters(n_theta=9, n_phi=11)
    g = make_grid(P.n_theta, P.n_phi)
    rng = np.random.default_rng(4)
    p = 2e6 * rng.random(g.shape)
    kin = Kinematics(np.array([0.0, 0.9, 0.2]), np.zeros(3), np.array([1.0, 0.5, -2.0]), 0.01)
    st = local_state(P, g, p, np.zeros(g.shape), kin)
    dp = 1e-3 * np.maximum(p, 1.0)
    plus = local_state(P, g, p + dp, np.zeros(g.shape), kin)
    minus = local_state(P, g, p - dp, np.zeros(g.shape), kin)
    same = (plus.film == st.film) & (minus.film == st.film)  # away from the Delta_b switch
    for name, d, a, b in zip(st.d_dp._fields, st.d_dp, plus.coeffs, minus.coeffs, strict=True):
        fd = (a - b) / (2.0 * dp)
        scale = np.abs(fd[same]).max()
        assert np.abs(d[same] - fd[same]).max() < 1e-5 * scale, name
