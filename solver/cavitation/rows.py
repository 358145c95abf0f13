"""The mass-conserving Reynolds rows on the sphere and their derivatives.

The rows of :mod:`solver.reynolds` with the film content ``rho h (1 - r)`` in place of
``rho h``: the Poiseuille fluxes are the same; the Couette flux through a face is the face
mean of ``u_theta`` (``u_phi``), the paper's central differences, times the film fraction
``1 - r`` of the node upwind of that face; the squeeze term is the change of the content.
With ``r = 0`` they are the rows of (17) (to round-off: the central difference is summed as
two face means). The scheme is verified in one dimension on the wavy slider
(:mod:`solver.cavitation.slider`, the same face means and upwind film fraction).

:func:`rows` gives the residual, :func:`jacobians` its derivatives in the fluid pressure
(through the node coefficients of :func:`solver.film.local_state`) and in the cavity
fraction, both as 5-point matrices on the interior unknowns (the upwind side of each face
held fixed: the derivative almost everywhere), :func:`stencils` the same as stencils and
:func:`rows_d_dn` the derivative in the eccentricity; :func:`fluid_mass` and
:func:`rim_inflow` are the two sides of their mass balance. The Newton steps on them are in
:mod:`solver.cavitation.sphere`.
"""

from __future__ import annotations

import numba
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from solver.film import Coefficients, LocalState
from solver.grid import Grid
from solver.reynolds import _geometry, stencil_matrix

Array = NDArray[np.float64]

_jit = numba.njit(cache=True, nogil=True)


def weighted(state: LocalState, weight: Array | None) -> LocalState:
    """``state`` with its content coefficient ``rho h`` and its derivatives multiplied by
    ``weight`` (nt, np) at each node, for the time derivative of :func:`rows` alone (the
    Couette and Poiseuille coefficients are the node's own); ``state`` itself without one."""
    if weight is None:
        return state
    d_dn = state.d_dn

    def scaled_d_dn() -> Coefficients:
        d = d_dn()
        return d._replace(u_t=d.u_t * weight)

    return state._replace(
        coeffs=state.coeffs._replace(u_t=state.coeffs.u_t * weight),
        d_dp=state.d_dp._replace(u_t=state.d_dp.u_t * weight),
        d_dn=scaled_d_dn,
    )


def content(state: LocalState, r: Array) -> Array:
    """The film content ``rho h (1 - r)``, (nt, np) kg/m^2."""
    return state.coeffs.u_t * (1.0 - r)


def rows(
    grid: Grid, R: float, dt: float, state: LocalState, p: Array, r: Array, before: Array
) -> Array:
    """The mass-conserving rows at the interior nodes, flattened row-major, kg/s.

    Parameters
    ----------
    state : LocalState
        The node coefficients at ``p`` (:func:`solver.film.local_state`).
    p : (nt, np) array
        Fluid pressure, Pa (rim nodes at p_0).
    r : (nt, np) array
        Cavity fraction (-), 0 at the rim (flooded).
    before : (nt, np) array
        The film content at the start of the step, kg/m^2.
    """
    c = state.coeffs
    out = np.empty((grid.theta.size - 2, grid.phi.size - 2))
    _rows(
        *_geometry(grid, R, dt),
        c.f,
        c.u_theta,
        c.u_phi,
        c.u_t,
        c.u_theta,
        c.u_phi,
        before,
        p,
        r,
        out,
    )
    return out.ravel()


def rows_d_dn(grid: Grid, R: float, dt: float, state: LocalState, p: Array, r: Array) -> Array:
    """``d rows / dn`` at fixed p and r, (n_unknowns, 3) (the rows are linear in the node
    coefficients; the upwind side of each face is the flow's)."""
    c, d = state.coeffs, state.d_dn()
    out = np.empty((3, grid.theta.size - 2, grid.phi.size - 2))
    _rows_d_dn(
        *_geometry(grid, R, dt), d.f, d.u_theta, d.u_phi, d.u_t, c.u_theta, c.u_phi, p, r, out
    )
    return np.ascontiguousarray(out.reshape(3, -1).T)


def stencils(
    grid: Grid, R: float, dt: float, state: LocalState, p: Array, r: Array
) -> tuple[Array, Array]:
    """``d rows / dp`` and ``d rows / dr`` as 5-point stencils (5, nt-2, np-2), laid out as
    :func:`solver.reynolds.pattern_values` takes them (centre, theta-, theta+, phi-, phi+)."""
    c, d = state.coeffs, state.d_dp
    shape = (5, grid.theta.size - 2, grid.phi.size - 2)
    Jp, Jr = np.zeros(shape), np.zeros(shape)
    _jacobians(
        *_geometry(grid, R, dt),
        c.f,
        c.u_theta,
        c.u_phi,
        c.u_t,
        d.f,
        d.u_theta,
        d.u_phi,
        d.u_t,
        p,
        r,
        Jp,
        Jr,
    )
    return Jp, Jr


def jacobians(
    grid: Grid, R: float, dt: float, state: LocalState, p: Array, r: Array
) -> tuple[sp.csc_matrix, sp.csc_matrix]:
    """``d rows / dp`` and ``d rows / dr`` on the interior unknowns, CSC."""
    Jp, Jr = stencils(grid, R, dt, state, p, r)
    return stencil_matrix(grid, Jp), stencil_matrix(grid, Jr)


@_jit
def _upwind(a, r_lo, r_hi):  # type: ignore[no-untyped-def]
    """The film fraction of the node upwind of a face with the mean flux ``a`` (from the
    lower-index node ``lo`` to ``hi`` when positive) and which one it is (0: lo, 1: hi)."""
    if a >= 0.0:
        return 1.0 - r_lo, 0
    return 1.0 - r_hi, 1


@_jit
def _rows(  # type: ignore[no-untyped-def]
    s,
    a_n,
    a_s,
    a_w,
    a_e,
    R,
    dt,
    w_t,
    w_p,
    f,
    u_theta,
    u_phi,
    u_t,
    v_theta,
    v_phi,
    before,
    p,
    r,
    out,
):
    """The rows into ``out``; the upwind side of each face is that of the face mean of
    ``v_theta`` (``v_phi``), the fluxes those of ``u_theta`` (``u_phi``)."""
    for i in range(1, p.shape[0] - 1):
        si = s[i]
        for j in range(1, p.shape[1] - 1):
            q_n = a_n[i] * 0.5 * (f[i, j] + f[i - 1, j]) * (p[i, j] - p[i - 1, j])
            q_s = a_s[i] * 0.5 * (f[i + 1, j] + f[i, j]) * (p[i + 1, j] - p[i, j])
            q_w = a_w[j] * 0.5 * (f[i, j] + f[i, j - 1]) * (p[i, j] - p[i, j - 1])
            q_e = a_e[j] * 0.5 * (f[i, j + 1] + f[i, j]) * (p[i, j + 1] - p[i, j])
            an = 0.5 * (u_theta[i - 1, j] + u_theta[i, j])
            as_ = 0.5 * (u_theta[i, j] + u_theta[i + 1, j])
            aw = 0.5 * (u_phi[i, j - 1] + u_phi[i, j])
            ae = 0.5 * (u_phi[i, j] + u_phi[i, j + 1])
            vn = v_theta[i - 1, j] + v_theta[i, j]
            vs = v_theta[i, j] + v_theta[i + 1, j]
            vw = v_phi[i, j - 1] + v_phi[i, j]
            ve = v_phi[i, j] + v_phi[i, j + 1]
            F_n = an * _upwind(vn, r[i - 1, j], r[i, j])[0]
            F_s = as_ * _upwind(vs, r[i, j], r[i + 1, j])[0]
            F_w = aw * _upwind(vw, r[i, j - 1], r[i, j])[0]
            F_e = ae * _upwind(ve, r[i, j], r[i, j + 1])[0]
            div = (F_s - F_n) / w_t[i] + (F_e - F_w) / w_p[j]
            squeeze = R * si * (u_t[i, j] * (1.0 - r[i, j]) - before[i, j]) / dt
            out[i - 1, j - 1] = si * (q_s - q_n) + (q_e - q_w) - R * si * (div + squeeze)


@_jit
def _rows_d_dn(  # type: ignore[no-untyped-def]
    s, a_n, a_s, a_w, a_e, R, dt, w_t, w_p, df, du_theta, du_phi, du_t, v_theta, v_phi, p, r, out
):
    """:func:`_rows` of the three derivatives ``df[k]``, ... (3, nt, np) into ``out[k]``
    (3, nt-2, np-2), with no content before (the rows are linear in the coefficients)."""
    zero = np.zeros(p.shape)
    geometry = (s, a_n, a_s, a_w, a_e, R, dt, w_t, w_p)
    for k in range(3):
        _rows(*geometry, df[k], du_theta[k], du_phi[k], du_t[k], v_theta, v_phi, zero, p, r, out[k])


@_jit
def _jacobians(  # type: ignore[no-untyped-def]
    s,
    a_n,
    a_s,
    a_w,
    a_e,
    R,
    dt,
    w_t,
    w_p,
    f,
    u_theta,
    u_phi,
    u_t,
    df,
    du_theta,
    du_phi,
    du_t,
    p,
    r,
    Jp,
    Jr,
):
    """Into Jp and Jr (5, nt-2, np-2): centre, theta-, theta+, phi-, phi+."""
    for i in range(1, p.shape[0] - 1):
        si = s[i]
        for j in range(1, p.shape[1] - 1):
            I, K = i - 1, j - 1
            # Poiseuille, as solver.reynolds._jacobian (written out, not called: numba's
            # on-disk cache does not see a change to a kernel of another file, see
            # solver.film)
            centre = 0.0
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
                Jp[k, I, K] = g * (0.5 * df[ni, nj] * dp + face)
            # Couette through the four faces: -R si (F_out - F_in) / w, F = a (1 - r_up)
            c = R * si
            # (lower node, upper node, stencil slot of lower, of upper, 1 / width, mean)
            for lo_i, lo_j, hi_i, hi_j, slot_lo, slot_hi, inv_w, sign in (
                (i - 1, j, i, j, 1, 0, 1.0 / w_t[i], -1.0),  # face n: enters
                (i, j, i + 1, j, 0, 2, 1.0 / w_t[i], 1.0),  # face s: leaves
                (i, j - 1, i, j, 3, 0, 1.0 / w_p[j], -1.0),  # face w: enters
                (i, j, i, j + 1, 0, 4, 1.0 / w_p[j], 1.0),  # face e: leaves
            ):
                if lo_i == hi_i:
                    u, du = u_phi, du_phi
                else:
                    u, du = u_theta, du_theta
                a = 0.5 * (u[lo_i, lo_j] + u[hi_i, hi_j])
                theta, up = _upwind(a, r[lo_i, lo_j], r[hi_i, hi_j])
                w = -c * sign * inv_w
                # d/dp of a (1 - r_up): the mean's two nodes
                if slot_lo == 0:
                    centre += w * 0.5 * du[lo_i, lo_j] * theta
                else:
                    Jp[slot_lo, I, K] += w * 0.5 * du[lo_i, lo_j] * theta
                if slot_hi == 0:
                    centre += w * 0.5 * du[hi_i, hi_j] * theta
                else:
                    Jp[slot_hi, I, K] += w * 0.5 * du[hi_i, hi_j] * theta
                # d/dr of the upwind node's film fraction
                slot = slot_lo if up == 0 else slot_hi
                Jr[slot, I, K] += -w * a
            # the squeeze of the content
            centre -= c * c * du_t[i, j] * (1.0 - r[i, j]) / dt
            Jr[0, I, K] += c * c * u_t[i, j] / dt
            Jp[0, I, K] = centre


def fluid_mass(grid: Grid, R: float, content: Array) -> float:
    """The fluid in the interior control volumes, ``sum R^2 sin(theta) dtheta dphi rho h
    (1 - r)`` over the interior nodes, kg (the rim nodes hold no balance)."""
    w = R * R * grid.sin_theta * np.outer(grid.theta_cell_width, grid.phi_cell_width)
    return float(np.sum((w * content)[1:-1, 1:-1]))


def rim_inflow(grid: Grid, R: float, state: LocalState, p: Array, r: Array) -> float:
    """The mass flow into the interior control volumes through their faces on the rim
    nodes, kg/s: Poiseuille and Couette, as :func:`rows` takes them. A solution of
    :func:`rows` = 0 changes :func:`fluid_mass` in a step by exactly this times the step
    (the interior faces cancel)."""
    c = state.coeffs
    f, ut, up = c.f, c.u_theta, c.u_phi
    sin_face = grid.sin_theta_face[:, 0]
    Dt, Dp = grid.theta_face_width, grid.phi_face_width
    wt, wp = grid.theta_cell_width, grid.phi_cell_width
    J = slice(1, -1)

    def couette(a: Array, r_lo: Array, r_hi: Array) -> Array:
        return a * np.where(a >= 0.0, 1.0 - r_lo, 1.0 - r_hi)

    total = 0.0
    # theta faces on the first and the last row, per unit phi width: sin f dp/dtheta, R F
    for lo, hi, sign in ((0, 1, 1.0), (-2, -1, -1.0)):
        fm = 0.5 * (f[lo, J] + f[hi, J])
        a = 0.5 * (ut[lo, J] + ut[hi, J])
        k = 0 if lo == 0 else -1
        flux = -sin_face[k] * fm * (p[hi, J] - p[lo, J]) / Dt[k] + R * couette(
            a, r[lo, J], r[hi, J]
        )
        total += sign * float(np.sum(wp[J] * flux))
    # phi faces on the first and the last column: per unit theta width, over sin(theta)
    I = slice(1, -1)
    s = grid.sin_theta[I, 0]
    for lo, hi, sign in ((0, 1, 1.0), (-2, -1, -1.0)):
        fm = 0.5 * (f[I, lo] + f[I, hi])
        a = 0.5 * (up[I, lo] + up[I, hi])
        k = 0 if lo == 0 else -1
        flux = -fm * (p[I, hi] - p[I, lo]) / Dp[k] / s + R * couette(a, r[I, lo], r[I, hi])
        total += sign * float(np.sum(wt[I] * flux))
    return total
