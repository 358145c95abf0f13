"""The compiled pieces of the mass-conserving Newton update.

:func:`assemble` is :func:`solver.cavitation.fbns.reduction` followed by the reduced
matrix and right-hand side of :func:`solver.cavitation.sphere.reduced_direction`, in one
compiled loop over the nodes: the stencils ``Jp``, ``Jr`` go straight into the values of the
grid's 5-point pattern (the order of :func:`solver.reynolds.pattern_values`) with the
columns scaled, and each row's right-hand side is summed in that pattern order.
:func:`project` is the line search's projection of a trial point
(:func:`solver.cavitation.sphere.bounded` with the switch points of
:func:`solver.newton.switch_points` at the trial's eccentricity) in one loop. Both do the
same arithmetic in the same order as the array expressions they stand for, so they give the
same bits (tested; the switch points' ``n . r_hat`` is a BLAS product in
:func:`~solver.newton.switch_points`, which a CPU with fused multiply-adds may round
otherwise), in about a third (a tenth) of their time at 41 x 41.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from solver.cavitation.fbns import Reduction
from solver.newton import SWITCH_MARGIN
from solver.parameters import Parameters

Array = NDArray[np.float64]

_jit = numba.njit(cache=True, nogil=True)


def assemble(
    Jp: Array, Jr: Array, M: Array, phi: Array, da: Array, db: Array, p_scale: float
) -> tuple[Reduction, Array, Array]:
    """The reduction of the complementarity rows and the reduced system on the pattern.

    Parameters
    ----------
    Jp, Jr : (5, a, b) arrays
        ``d rows / dp`` (kg/s/Pa) and ``d rows / dr`` (kg/s) as stencils (centre, theta-,
        theta+, phi-, phi+) on the ``a x b`` interior nodes.
    M : (a b,) array
        The rows, kg/s.
    phi, da, db : (a b,) arrays
        The Fischer-Burmeister rows of ``p / p_scale`` and ``r`` and their partials.
    p_scale : float
        Pa.

    Returns
    -------
    reduction : Reduction
        As :func:`solver.cavitation.fbns.reduction` gives it.
    K : (nnz,) array
        The reduced matrix's values on the pattern (``Grid.rows``, ``Grid.cols``), kg/s per
        unit of the kept unknown.
    b : (a b,) array
        Its right-hand side ``-M - A_p a_p - A_r a_r``, kg/s.
    """
    _, a, b_ = Jp.shape
    m = a * b_
    S_p, a_p, S_r, a_r = np.empty(m), np.empty(m), np.empty(m), np.empty(m)
    K = np.empty(m + 2 * (a - 1) * b_ + 2 * a * (b_ - 1))
    rhs = np.empty(m)
    _assemble(Jp, Jr, M, phi, da, db, float(p_scale), S_p, a_p, S_r, a_r, K, rhs)
    return Reduction(S_p, a_p, S_r, a_r), K, rhs


@_jit
def _assemble(  # type: ignore[no-untyped-def]
    Jp, Jr, M, phi, da, db, p_scale, S_p, a_p, S_r, a_r, K, rhs
):  # pragma: no cover - compiled
    """Into S_p, a_p, S_r, a_r (m,), K (nnz,) and rhs (m,)."""
    _, a, b = Jp.shape
    m = a * b
    for q in range(m):
        if db[q] >= da[q]:  # the pressure kept
            S_p[q], a_p[q] = 1.0, 0.0
            S_r[q], a_r[q] = -da[q] / p_scale / db[q], -phi[q] / db[q]
        else:  # the cavity fraction kept
            S_p[q], a_p[q] = -p_scale * db[q] / da[q], -p_scale * phi[q] / da[q]
            S_r[q], a_r[q] = 1.0, 0.0
    # block offsets of the pattern: centre, theta-, theta+, phi-, phi+
    o1 = m
    o2 = o1 + (a - 1) * b
    o3 = o2 + (a - 1) * b
    o4 = o3 + a * (b - 1)
    for i in range(a):
        for j in range(b):
            q = i * b + j
            K[q] = Jp[0, i, j] * S_p[q] + Jr[0, i, j] * S_r[q]
            s = 0.0  # as a sum from zero (the sign of a zero row kept: +0 + -0 = +0)
            s += Jp[0, i, j] * a_p[q] + Jr[0, i, j] * a_r[q]
            if i > 0:
                c = q - b
                K[o1 + (i - 1) * b + j] = Jp[1, i, j] * S_p[c] + Jr[1, i, j] * S_r[c]
                s += Jp[1, i, j] * a_p[c] + Jr[1, i, j] * a_r[c]
            if i < a - 1:
                c = q + b
                K[o2 + i * b + j] = Jp[2, i, j] * S_p[c] + Jr[2, i, j] * S_r[c]
                s += Jp[2, i, j] * a_p[c] + Jr[2, i, j] * a_r[c]
            if j > 0:
                c = q - 1
                K[o3 + i * (b - 1) + j - 1] = Jp[3, i, j] * S_p[c] + Jr[3, i, j] * S_r[c]
                s += Jp[3, i, j] * a_p[c] + Jr[3, i, j] * a_r[c]
            if j < b - 1:
                c = q + 1
                K[o4 + i * (b - 1) + j] = Jp[4, i, j] * S_p[c] + Jr[4, i, j] * S_r[c]
                s += Jp[4, i, j] * a_p[c] + Jr[4, i, j] * a_r[c]
            rhs[q] = -M[q] - s


def project(P: Parameters, x: Array, film: NDArray[np.bool_], r_hat: Array, u_w: Array) -> Array:
    """A trial point ``x`` (p, r and n stacked: (2 m + 3,)) moved into the bounds of the
    step, as :func:`solver.cavitation.sphere.bounded` moves it with the switch points at
    its own eccentricity ``x[2 m:]``.

    Parameters
    ----------
    film : (m,) bool array
        The interior nodes in film at the iterate the trial is made from.
    r_hat : (3, m) array
        The interior nodes' unit normals.
    u_w : (m,) array
        The interior nodes' linear wear, m.

    Returns
    -------
    (2 m + 3,) array
    """
    out = np.empty_like(x)
    K = np.array([P.clearance, P.boundary_layer, P.k_d, P.pressure_cap, SWITCH_MARGIN])
    _project(np.ascontiguousarray(x, dtype=float), film, r_hat, u_w, K, out)
    return out


@_jit
def _project(x, film, r_hat, u_w, K, out):  # type: ignore[no-untyped-def]  # pragma: no cover
    """Into ``out`` (2 m + 3,); ``K`` = (clearance, Delta_b, k_d, pressure cap, margin)."""
    c, Db, k_d, cap, margin = K[0], K[1], K[2], K[3], K[4]
    m = film.size
    n0, n1, n2 = x[2 * m], x[2 * m + 1], x[2 * m + 2]
    for q in range(m):
        v = x[q]
        if not film[q]:
            cos = n0 * r_hat[0, q] + n1 * r_hat[1, q] + n2 * r_hat[2, q]
            switch = max((Db - (c * (1.0 - cos) + u_w[q])) / k_d, 0.0)
            limit = switch * (1.0 + margin) + margin
            if limit < v or limit != limit:  # np.minimum: a NaN limit gives NaN
                v = limit
        out[q] = min(max(v, 0.0), cap)
        out[m + q] = min(max(x[m + q], 0.0), 1.0)
    out[2 * m] = n0
    out[2 * m + 1] = n1
    out[2 * m + 2] = n2
