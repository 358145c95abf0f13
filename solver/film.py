"""Film, deformation, contact and surface velocities: eqs. (8)-(12), (18)-(25), (28).

:func:`local_state` evaluates every node-local quantity of the model for a pressure field
and an eccentricity, together with the derivatives that Newton's method needs: with respect
to the node's own fluid pressure (the paper's (32)-(35)) and with respect to the three
components of the dimensionless eccentricity n (for the coupled algorithm). Every
quantity at a node depends only on that node's pressure, so the derivatives are local.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from solver.fluid import density, viscosity
from solver.grid import Grid
from solver.parameters import Parameters

Array = NDArray[np.float64]


class Kinematics(NamedTuple):
    """Inputs of one step that do not depend on the pressure."""

    n: Array
    """(3,) dimensionless eccentricity, cup frame."""
    n_prev: Array
    """(3,) eccentricity of the previous step."""
    omega: Array
    """(3,) angular velocity of the head, cup frame, rad/s."""
    dt: float
    """Time step, s."""


class Coefficients(NamedTuple):
    """Coefficients of the discrete Reynolds equation (30) and their derivatives."""

    f: Array
    """(nt, np) rho h^3 / (12 mu), kg s / m  (Pa^-1 m^3 s^-1 x kg/m^3)."""
    u_theta: Array
    """(nt, np) sin(theta) rho h U_theta, kg/(m s)."""
    u_phi: Array
    """(nt, np) rho h U_phi, kg/(m s)."""
    u_t: Array
    """(nt, np) rho h, kg/m^2."""


class LocalState(NamedTuple):
    """Node-local fields for one (p, n) and their derivatives."""

    h: Array
    """(nt, np) film thickness max(Delta_b, h0), m, eqs. (9), (20)."""
    h0: Array
    """(nt, np) h_g + k_d p + u_w, m."""
    film: NDArray[np.bool_]
    """(nt, np) True where h0 > Delta_b (no contact)."""
    p_c: Array
    """(nt, np) contact pressure, Pa, eq. (10)."""
    p_t: Array
    """(nt, np) total pressure p + p_c, Pa, eq. (12)."""
    v_sl: Array
    """(nt, np) sliding speed, m/s, eq. (25)."""
    coeffs: Coefficients
    d_dp: Callable[[], Coefficients]
    """Returns the derivatives with respect to the node's own fluid pressure, per Pa
    (eqs. (32)-(35)); computed on demand, only the Jacobian needs them."""
    dpt_dp: Array
    """(nt, np) d p_t / d p: 1 in the film, 0 in contact."""
    dpt_dn: Array
    """(3, nt, np) d p_t / d n."""
    vary: Callable[[Array | float, Array, Array, Array], Coefficients]
    """Chain rule (32)-(35) for a variation (dp, dh, dU_theta, dU_phi) of the inputs."""
    velocity_dn: Callable[[], tuple[Array, Array, Array]]
    """Returns (3, nt, np) dh/dn, dU_theta/dn, dU_phi/dn (inputs of
    :func:`eccentricity_derivatives`), computed on demand."""


def eccentricity_derivatives(st: LocalState) -> Coefficients:
    """Derivatives of the coefficients with respect to n, each field (3, nt, np).

    Only the outer Newton step needs them, so they are computed on demand.
    """
    dh_dn, dUt_dn, dUp_dn = st.velocity_dn()
    return st.vary(0.0, dh_dn, dUt_dn, dUp_dn)


def geometric_gap(P: Parameters, grid: Grid, n: Array) -> Array:
    """Rigid gap ``h_g = c (1 - n . r_hat)`` of eq. (18), (nt, np) m."""
    return P.clearance * (1.0 - np.tensordot(n, grid.r_hat, axes=1))


def local_state(P: Parameters, grid: Grid, p: Array, u_w: Array, kin: Kinematics) -> LocalState:
    """Evaluate the model at every node.

    Parameters
    ----------
    P : Parameters
    grid : Grid
    p : (nt, np) array
        Fluid pressure, Pa (rim nodes at p_0).
    u_w : (nt, np) array
        Linear wear of the previous step, m (eq. (28)).
    kin : Kinematics
    """
    c, k_d, R, Db = P.clearance, P.k_d, P.cup_radius, P.boundary_layer
    r_hat, e_t, e_p = grid.r_hat, grid.e_theta, grid.e_phi
    n = kin.n
    # gap and contact, (8)-(12), (18), (20)
    h0 = geometric_gap(P, grid, n) + k_d * p + u_w
    film = h0 > Db
    h = np.where(film, h0, Db)
    p_c = np.where(film, 0.0, (Db - h0) / k_d)
    p_t = p + p_c
    dh_dp = np.where(film, k_d, 0.0)
    dh_dn = -c * r_hat * film  # (3, nt, np)
    dpt_dp = film.astype(float)
    dpt_dn = c * r_hat * (~film) / k_d
    # velocities (21)-(24): v = 1/2 [e_dot - w x e + (R - h) w x r_hat]
    w = kin.omega
    e = c * n
    e_dot = c * (n - kin.n_prev) / kin.dt
    a = e_dot - np.cross(w, e)
    # (w x r_hat) . e_theta = w . (r_hat x e_theta) = w . e_phi, and likewise -w . e_theta
    W_t = np.tensordot(w, e_p, axes=1)
    W_p = -np.tensordot(w, e_t, axes=1)
    U_t = 0.5 * (np.tensordot(a, e_t, axes=1) + (R - h) * W_t)
    U_p = 0.5 * (np.tensordot(a, e_p, axes=1) + (R - h) * W_p)
    dUt_dp = -0.5 * W_t * dh_dp
    dUp_dp = -0.5 * W_p * dh_dp
    # fluid (5)-(7)
    v_sl = 2.0 * np.hypot(U_t, U_p)
    gamma = v_sl / h
    rho, drho = density(P, p)
    mu, dmu_dgamma, dmu_dp = viscosity(P, gamma, p)
    f = rho * h**3 / (12.0 * mu)
    sin_t = grid.sin_theta
    coeffs = Coefficients(f, sin_t * rho * h * U_t, rho * h * U_p, rho * h)
    inv_vsl = np.where(v_sl > 0.0, 1.0 / np.where(v_sl > 0.0, v_sl, 1.0), 0.0)

    def vary(dp: Array | float, dh: Array, dUt: Array, dUp: Array) -> Coefficients:
        """Chain rule (32)-(35) for a variation (dp, dh, dU) of the node's inputs."""
        dv_sl = 4.0 * (U_t * dUt + U_p * dUp) * inv_vsl
        dgamma = (dv_sl * h - v_sl * dh) / h**2
        d_rho = drho * dp
        d_mu = dmu_dgamma * dgamma + dmu_dp * dp
        df = d_rho * h**3 / (12.0 * mu) + rho * h**2 * dh / (4.0 * mu) - f * d_mu / mu
        d_rh = d_rho * h + rho * dh
        return Coefficients(
            df, sin_t * (d_rh * U_t + rho * h * dUt), d_rh * U_p + rho * h * dUp, d_rh
        )

    def velocity_dn() -> tuple[Array, Array, Array]:
        # dU/dn at fixed h: 1/2 c [e_hat_k / dt - (e_hat x w)_k], plus the lever arm via h
        t_x_w = np.cross(e_t, w[:, None, None], axis=0)
        p_x_w = np.cross(e_p, w[:, None, None], axis=0)
        dUt_dn = 0.5 * c * (e_t / kin.dt - t_x_w) - 0.5 * W_t * dh_dn
        dUp_dn = 0.5 * c * (e_p / kin.dt - p_x_w) - 0.5 * W_p * dh_dn
        return dh_dn, dUt_dn, dUp_dn

    return LocalState(
        h=h,
        h0=h0,
        film=film,
        p_c=p_c,
        p_t=p_t,
        v_sl=v_sl,
        coeffs=coeffs,
        d_dp=lambda: vary(1.0, dh_dp, dUt_dp, dUp_dp),
        dpt_dp=dpt_dp,
        dpt_dn=dpt_dn,
        vary=vary,
        velocity_dn=velocity_dn,
    )
