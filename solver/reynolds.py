"""Discrete spherical Reynolds equation (17), (27)-(37): residual, analytic Jacobian, loads.

Conservative finite volumes: the Poiseuille flux ``f dp`` is taken at cell faces with the
face value of ``f`` the mean of its two nodes; the Couette terms are the same face-mean form
(central differences); the squeeze term is backward Euler at fixed (theta, phi). With the
face spacings ``Dt_{i+1/2} = theta_{i+1} - theta_i`` and the control widths
``dt_i = (theta_{i+1} - theta_{i-1}) / 2`` (likewise ``Dp``, ``dp`` in phi), each interior
node (i, j) gives

    R_ij = sin(theta_i) [sin(theta_{i+1/2}) f_{i+1/2,j} (p_{i+1,j} - p_ij) / Dt_{i+1/2}
                         - sin(theta_{i-1/2}) f_{i-1/2,j} (p_ij - p_{i-1,j}) / Dt_{i-1/2}] / dt_i
           + [f_{i,j+1/2} (p_{i,j+1} - p_ij) / Dp_{j+1/2}
              - f_{i,j-1/2} (p_ij - p_{i,j-1}) / Dp_{j-1/2}] / dp_j
           - R sin(theta_i) [(u_theta_{i+1,j} - u_theta_{i-1,j}) / (2 dt_i)
                             + (u_phi_{i,j+1} - u_phi_{i,j-1}) / (2 dp_j)
                             + R sin(theta_i) (u_t,ij - u_t,ij^(n-1)) / dt]

in units of kg/s (Pa x kg s/m x 1/rad^2 ...); rows are unscaled, as in eq. (31). On the
uniform grid every spacing is d_theta (d_phi), which is the paper's finite-difference form.
The rows and their Jacobian are compiled loops over the interior nodes (numba:
:func:`_rows`, :func:`_jacobian`), 4-6x faster than the same stencil as numpy slices.
"""

from __future__ import annotations

import numba
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from solver.film import LocalState
from solver.grid import Grid

Array = NDArray[np.float64]


def residual(
    grid: Grid, R: float, dt: float, state: LocalState, p: Array, u_t_prev: Array
) -> Array:
    """Reynolds residual at the interior nodes, flattened row-major, eq. (31)."""
    c = state.coeffs
    out = np.empty((grid.theta.size - 2, grid.phi.size - 2))
    _rows(*_geometry(grid, R, dt), c.f, c.u_theta, c.u_phi, c.u_t, u_t_prev, p, out)
    return out.ravel()


def jacobian_stencil(grid: Grid, R: float, dt: float, state: LocalState, p: Array) -> Array:
    """The analytic Jacobian (36) as a 5-point stencil, (5, nt-2, np-2): the centre, theta-,
    theta+, phi-, phi+ coupling of each interior row; couplings to rim nodes are 0."""
    c, d = state.coeffs, state.d_dp
    J = np.empty((5, grid.theta.size - 2, grid.phi.size - 2))
    _jacobian(*_geometry(grid, R, dt), c.f, d.f, d.u_theta, d.u_phi, d.u_t, p, J)
    J[1, 0, :] = J[2, -1, :] = J[3, :, 0] = J[4, :, -1] = 0.0
    return J


def jacobian_data(grid: Grid, R: float, dt: float, state: LocalState, p: Array) -> Array:
    """Values of the analytic Jacobian (36) on the pattern of :func:`solver.grid.make_grid`.

    Returned in the pattern's order: centre, theta-, theta+, phi-, phi+ blocks.
    """
    return pattern_values(jacobian_stencil(grid, R, dt, state, p))


def pattern_values(J: Array) -> Array:
    """A 5-point stencil (5, nt-2, np-2), laid out as :func:`jacobian_stencil`'s (centre,
    theta-, theta+, phi-, phi+), as values on the grid's pattern (couplings to rim nodes
    dropped)."""
    return np.concatenate(
        [
            J[0].ravel(),
            J[1, 1:, :].ravel(),
            J[2, :-1, :].ravel(),
            J[3, :, 1:].ravel(),
            J[4, :, :-1].ravel(),
        ]
    )


def jacobian(grid: Grid, R: float, dt: float, state: LocalState, p: Array) -> sp.csc_matrix:
    """Analytic Jacobian ``dR/dp`` (n_unknowns x n_unknowns), CSC."""
    return stencil_matrix(grid, jacobian_stencil(grid, R, dt, state, p))


def stencil_matrix(grid: Grid, J: Array) -> sp.csc_matrix:
    """A 5-point stencil (5, nt-2, np-2) (:func:`pattern_values`) as a CSC matrix on the
    interior unknowns."""
    n = grid.n_unknowns
    data = pattern_values(J)[grid.csc_order]
    return sp.csc_matrix((data, grid.csc_indices, grid.csc_indptr), shape=(n, n))


def residual_d_dn(grid: Grid, R: float, dt: float, state: LocalState, p: Array) -> Array:
    """``dR/dn`` at fixed fluid pressure, (n_unknowns, 3)."""
    d = state.d_dn()  # fields (3, nt, np)
    out = np.empty((3, grid.theta.size - 2, grid.phi.size - 2))
    geometry = _geometry(grid, R, dt)
    zero = np.zeros(grid.shape)
    for k in range(3):
        _rows(*geometry, d.f[k], d.u_theta[k], d.u_phi[k], d.u_t[k], zero, p, out[k])
    return np.ascontiguousarray(out.reshape(3, -1).T)


def _geometry(
    grid: Grid, R: float, dt: float
) -> tuple[Array, Array, Array, Array, Array, float, float, Array, Array]:
    """The grid factors of the rows: sin(theta_i) (nt,); the face coefficients of
    :attr:`solver.grid.Grid.face_coefficients`; R (m); dt (s); the control widths dt_i
    (nt,) and dp_j (np,), rad."""
    a_n, a_s, a_w, a_e = grid.face_coefficients
    return (
        grid.sin_theta[:, 0],
        a_n,
        a_s,
        a_w,
        a_e,
        R,
        dt,
        grid.theta_cell_width,
        grid.phi_cell_width,
    )


_jit = numba.njit(cache=True, nogil=True)


@_jit
def _rows(  # type: ignore[no-untyped-def]
    s, a_n, a_s, a_w, a_e, R, dt, w_t, w_p, f, u_theta, u_phi, u_t, u_t_prev, p, out
):
    """The rows of (27) written out in the module docstring, into ``out`` (nt-2, np-2)."""
    for i in range(1, p.shape[0] - 1):
        si = s[i]
        for j in range(1, p.shape[1] - 1):
            q_n = a_n[i] * 0.5 * (f[i, j] + f[i - 1, j]) * (p[i, j] - p[i - 1, j])
            q_s = a_s[i] * 0.5 * (f[i + 1, j] + f[i, j]) * (p[i + 1, j] - p[i, j])
            q_w = a_w[j] * 0.5 * (f[i, j] + f[i, j - 1]) * (p[i, j] - p[i, j - 1])
            q_e = a_e[j] * 0.5 * (f[i, j + 1] + f[i, j]) * (p[i, j + 1] - p[i, j])
            div = (u_theta[i + 1, j] - u_theta[i - 1, j]) / (2.0 * w_t[i]) + (
                u_phi[i, j + 1] - u_phi[i, j - 1]
            ) / (2.0 * w_p[j])
            squeeze = R * si * (u_t[i, j] - u_t_prev[i, j]) / dt
            out[i - 1, j - 1] = si * (q_s - q_n) + (q_e - q_w) - R * si * (div + squeeze)


@_jit
def _jacobian(  # type: ignore[no-untyped-def]
    s, a_n, a_s, a_w, a_e, R, dt, c_t, c_p, f, df, du_theta, du_phi, du_t, p, J
):
    """Derivatives of :func:`_rows` with respect to the centre and the theta-, theta+,
    phi-, phi+ neighbours' pressures, into J (5, nt-2, np-2)."""
    for i in range(1, p.shape[0] - 1):
        si = s[i]
        w_t = R * si / (2.0 * c_t[i])
        for j in range(1, p.shape[1] - 1):
            w_p = R * si / (2.0 * c_p[j])
            centre = -R * R * si * si * du_t[i, j] / dt
            k = 0
            for ni, nj, g in (
                (i - 1, j, si * a_n[i]),
                (i + 1, j, si * a_s[i]),
                (i, j - 1, a_w[j]),
                (i, j + 1, a_e[j]),
            ):
                dp = p[ni, nj] - p[i, j]
                face = 0.5 * (f[i, j] + f[ni, nj])
                centre += g * (0.5 * df[i, j] * dp - face)
                k += 1
                J[k, i - 1, j - 1] = g * (0.5 * df[ni, nj] * dp + face)
            J[0, i - 1, j - 1] = centre
            J[1, i - 1, j - 1] += w_t * du_theta[i - 1, j]
            J[2, i - 1, j - 1] -= w_t * du_theta[i + 1, j]
            J[3, i - 1, j - 1] += w_p * du_phi[i, j - 1]
            J[4, i - 1, j - 1] -= w_p * du_phi[i, j + 1]


def area_weights(grid: Grid, R: float) -> Array:
    """Quadrature weights of ``R^2 sin(theta) dtheta dphi``, (nt, np) m^2."""
    return R * R * grid.sin_theta * grid.weights


def load(grid: Grid, R: float, p_t: Array) -> Array:
    """Load ``N = integral p_t r_hat dA`` of eq. (26), (3,) N."""
    # the product of np.tensordot(r_hat, A p_t, axes=([1, 2], [0, 1])), without its overhead
    weighted = (area_weights(grid, R) * p_t).reshape(-1, 1)
    return np.asarray(np.dot(grid.r_hat.reshape(3, -1), weighted)[:, 0], dtype=np.float64)


def load_weights(grid: Grid, R: float) -> Array:
    """``r_hat`` times the quadrature weights of :func:`area_weights`, (3, nt, np) m^2: the
    load (26) is their sum against ``p_t``."""
    return grid.r_hat * area_weights(grid, R)


def load_derivatives(
    grid: Grid, R: float, state: LocalState, weights: Array | None = None
) -> tuple[Array, Array]:
    """``dN/dp`` (3, n_unknowns) at the interior nodes and ``dN/dn`` (3, 3); ``weights``
    are :func:`load_weights` when the caller has them already."""
    rA = load_weights(grid, R) if weights is None else weights
    dN_dp = (rA[:, 1:-1, 1:-1] * state.dpt_dp[1:-1, 1:-1]).reshape(3, -1)
    dN_dn = np.einsum('inm,knm->ik', rA, state.dpt_dn)
    return dN_dp, dN_dn


def volume(grid: Grid, R: float, u: Array) -> float:
    """``integral u dA`` of eq. (26), m^3 for u in m."""
    return float(np.sum(area_weights(grid, R) * u))
