"""Discrete spherical Reynolds equation (17), (27)-(37): residual, analytic Jacobian, loads.

Conservative finite differences: the Poiseuille flux ``f dp`` is taken at cell faces with
the face value of ``f`` the mean of its two nodes; the Couette terms are central differences
(the same face-mean form); the squeeze term is backward Euler at fixed (theta, phi). Each
interior node (i, j) gives

    R_ij = sin(theta_i) [sin(theta_{i+1/2}) f_{i+1/2,j} (p_{i+1,j} - p_ij)
                         - sin(theta_{i-1/2}) f_{i-1/2,j} (p_ij - p_{i-1,j})] / d_theta^2
           + [f_{i,j+1/2} (p_{i,j+1} - p_ij) - f_{i,j-1/2} (p_ij - p_{i,j-1})] / d_phi^2
           - R sin(theta_i) [(u_theta_{i+1,j} - u_theta_{i-1,j}) / (2 d_theta)
                             + (u_phi_{i,j+1} - u_phi_{i,j-1}) / (2 d_phi)
                             + R sin(theta_i) (u_t,ij - u_t,ij^(n-1)) / dt]

in units of kg/s (Pa x kg s/m x 1/rad^2 ...); rows are unscaled, as in eq. (31).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from solver.film import Coefficients, LocalState, eccentricity_derivatives
from solver.grid import Grid

Array = NDArray[np.float64]


def _face_coefficients(grid: Grid) -> tuple[Array, Array]:
    """Geometric factors of the theta faces (nt-1, 1) and the phi faces (scalar)."""
    a_t = grid.sin_theta_face / grid.d_theta**2
    a_p = np.array(1.0 / grid.d_phi**2)
    return a_t, a_p


def _poiseuille(grid: Grid, f: Array, p: Array) -> Array:
    """Interior values of the left-hand side of (27), (..., nt-2, np-2) for f of shape
    (..., nt, np)."""
    a_t, a_p = _face_coefficients(grid)
    q_t = a_t * 0.5 * (f[..., 1:, :] + f[..., :-1, :]) * (p[1:, :] - p[:-1, :])  # (nt-1, np)
    q_p = a_p * 0.5 * (f[..., :, 1:] + f[..., :, :-1]) * (p[:, 1:] - p[:, :-1])  # (nt, np-1)
    s = grid.sin_theta[1:-1]
    return s * (q_t[..., 1:, 1:-1] - q_t[..., :-1, 1:-1]) + (
        q_p[..., 1:-1, 1:] - q_p[..., 1:-1, :-1]
    )


def _sources(grid: Grid, R: float, dt: float, c: Coefficients, u_t_prev: Array | float) -> Array:
    """Interior values of the right-hand side of (27), (..., nt-2, np-2)."""
    s = grid.sin_theta[1:-1]
    div = (c.u_theta[..., 2:, 1:-1] - c.u_theta[..., :-2, 1:-1]) / (2.0 * grid.d_theta) + (
        c.u_phi[..., 1:-1, 2:] - c.u_phi[..., 1:-1, :-2]
    ) / (2.0 * grid.d_phi)
    squeeze = R * s * (c.u_t[..., 1:-1, 1:-1] - u_t_prev) / dt
    return R * s * (div + squeeze)


def residual(
    grid: Grid, R: float, dt: float, state: LocalState, p: Array, u_t_prev: Array
) -> Array:
    """Reynolds residual at the interior nodes, flattened row-major, eq. (31)."""
    c = state.coeffs
    return (_poiseuille(grid, c.f, p) - _sources(grid, R, dt, c, u_t_prev[1:-1, 1:-1])).ravel()


def jacobian_data(grid: Grid, R: float, dt: float, state: LocalState, p: Array) -> Array:
    """Values of the analytic Jacobian (36) on the pattern of :func:`solver.grid.make_grid`.

    Returned in the pattern's order: centre, theta-, theta+, phi-, phi+ blocks.
    """
    a_t, a_p = _face_coefficients(grid)
    d = state.d_dp()
    f, df = state.coeffs.f, d.f
    s = grid.sin_theta[1:-1]
    I = (slice(1, -1), slice(1, -1))
    pc = p[I]
    # (neighbour slice, geometric factor) for theta-, theta+, phi-, phi+
    nbs = (
        ((slice(0, -2), slice(1, -1)), s * a_t[:-1]),
        ((slice(2, None), slice(1, -1)), s * a_t[1:]),
        ((slice(1, -1), slice(0, -2)), a_p),
        ((slice(1, -1), slice(2, None)), a_p),
    )
    centre = np.zeros_like(pc)
    off = []
    for nb, g in nbs:
        dp = p[nb] - pc
        face = 0.5 * (f[I] + f[nb])
        centre += g * (0.5 * df[I] * dp - face)
        off.append(g * (0.5 * df[nb] * dp + face))
    w_t = R * s / (2.0 * grid.d_theta)
    w_p = R * s / (2.0 * grid.d_phi)
    centre -= R * R * s * s * d.u_t[I] / dt
    off[0] = off[0] + w_t * d.u_theta[nbs[0][0]]
    off[1] = off[1] - w_t * d.u_theta[nbs[1][0]]
    off[2] = off[2] + w_p * d.u_phi[nbs[2][0]]
    off[3] = off[3] - w_p * d.u_phi[nbs[3][0]]
    return np.concatenate(
        [
            centre.ravel(),
            off[0][1:, :].ravel(),
            off[1][:-1, :].ravel(),
            off[2][:, 1:].ravel(),
            off[3][:, :-1].ravel(),
        ]
    )


def jacobian(grid: Grid, R: float, dt: float, state: LocalState, p: Array) -> sp.csc_matrix:
    """Analytic Jacobian ``dR/dp`` (n_unknowns x n_unknowns), CSC."""
    n = grid.n_unknowns
    data = jacobian_data(grid, R, dt, state, p)[grid.csc_order]
    return sp.csc_matrix((data, grid.csc_indices, grid.csc_indptr), shape=(n, n))


def residual_d_dn(grid: Grid, R: float, dt: float, state: LocalState, p: Array) -> Array:
    """``dR/dn`` at fixed fluid pressure, (n_unknowns, 3)."""
    d = eccentricity_derivatives(state)  # fields (3, nt, np)
    dR = _poiseuille(grid, d.f, p) - _sources(grid, R, dt, d, 0.0)
    return np.ascontiguousarray(dR.reshape(3, -1).T)


def area_weights(grid: Grid, R: float) -> Array:
    """Quadrature weights of ``R^2 sin(theta) dtheta dphi``, (nt, np) m^2."""
    return R * R * grid.sin_theta * grid.weights


def load(grid: Grid, R: float, p_t: Array) -> Array:
    """Load ``N = integral p_t r_hat dA`` of eq. (26), (3,) N."""
    return np.tensordot(grid.r_hat, area_weights(grid, R) * p_t, axes=([1, 2], [0, 1]))


def load_derivatives(grid: Grid, R: float, state: LocalState) -> tuple[Array, Array]:
    """``dN/dp`` (3, n_unknowns) at the interior nodes and ``dN/dn`` (3, 3)."""
    A = area_weights(grid, R)
    dN_dp = (grid.r_hat * A * state.dpt_dp)[:, 1:-1, 1:-1].reshape(3, -1)
    dN_dn = np.einsum('inm,knm->ik', grid.r_hat * A, state.dpt_dn)
    return dN_dp, dN_dn


def volume(grid: Grid, R: float, u: Array) -> float:
    """``integral u dA`` of eq. (26), m^3 for u in m."""
    return float(np.sum(area_weights(grid, R) * u))
