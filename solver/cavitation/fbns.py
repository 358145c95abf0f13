"""Semismooth Newton on the Fischer-Burmeister reformulation of a complementarity system.

The mass balance ``M(p, r) = 0`` (n equations) and the complementarity of the pressure and
the cavity fraction, ``p >= 0, r >= 0, p r = 0``, are written as the 2 n equations

    M(p, r) = 0,     phi(p / p_s, r) = 0,     phi(a, b) = a + b - sqrt(a^2 + b^2),

(``phi = 0`` exactly when ``a >= 0, b >= 0, a b = 0``; ``p_s`` scales the pressure to the
size of ``r``). Newton's matrix takes the B-derivative of ``phi`` (at ``a = b = 0`` the
element ``1 - 1/sqrt(2)`` of both partials) and the step is damped by an Armijo line
search on ``|F|^2 / 2``. The whole bordered system is factorised at once (sparse LU); the
Schur reduction onto p of Woloszynski et al. (2015) is an optimisation of the same step.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from solver.errors import ConvergenceError

Array = NDArray[np.float64]
Balance = Callable[[Array, Array], tuple[Array, sp.spmatrix, sp.spmatrix]]
"""``(p, r) -> (M, dM/dp, dM/dr)``: the mass balance (n,) and its two (n, n) Jacobians."""

ARMIJO = 1e-4
"""Sufficient decrease of the merit function |F|^2 / 2 a damped step must give."""
MAX_HALVINGS = 30
CORNER = 1.0 - 1.0 / np.sqrt(2.0)
"""Both partials of phi at the corner a = b = 0 (an element of its B-derivative)."""


def fischer_burmeister(a: Array, b: Array) -> tuple[Array, Array, Array]:
    """``phi(a, b) = a + b - sqrt(a^2 + b^2)`` and its partials ``(phi, dphi/da, dphi/db)``,
    elementwise; at ``a = b = 0`` both partials are :data:`CORNER`."""
    rho = np.hypot(a, b)
    phi = a + b - rho
    corner = rho == 0.0
    safe = np.where(corner, 1.0, rho)
    da = np.where(corner, CORNER, 1.0 - a / safe)
    db = np.where(corner, CORNER, 1.0 - b / safe)
    return phi, da, db


@dataclass
class History:
    """Convergence history: one entry per Newton update."""

    residual: list[float] = field(default_factory=list)
    """max(|M| / m_s, |phi|) before each update (-)."""
    step: list[float] = field(default_factory=list)
    """Damping factor of each update (1 = full step)."""


@dataclass(frozen=True)
class Solution:
    p: Array
    """(n,) pressure."""
    r: Array
    """(n,) cavity fraction, 0 in full film."""
    history: History


def solve(
    balance: Balance,
    p0: Array,
    r0: Array,
    p_scale: float,
    m_scale: float,
    *,
    tol: float = 1e-10,
    max_iterations: int = 100,
) -> Solution:
    """Solve ``M(p, r) = 0`` with ``p >= 0, r >= 0, p r = 0``.

    Parameters
    ----------
    balance : callable
        ``(p, r) -> (M, dM/dp, dM/dr)``, see :data:`Balance`.
    p0, r0 : (n,) arrays
        Starting point.
    p_scale : float
        Pressure scale ``p_s`` of the complementarity rows (same unit as p).
    m_scale : float
        Scale of the mass balance rows (same unit as M): the merit weighs ``M / m_s`` and
        ``phi`` alike.
    tol : float
        Converged when ``max(|M| / m_s, |phi|)`` is at most ``tol``.
    max_iterations : int

    Raises
    ------
    ConvergenceError
        Not converged in ``max_iterations`` updates, a singular Newton matrix, or no damped
        step that decreases the merit.
    """
    p, r = np.asarray(p0, dtype=float).copy(), np.asarray(r0, dtype=float).copy()
    hist = History()

    def system(p: Array, r: Array) -> tuple[Array, sp.spmatrix, sp.spmatrix, Array, Array]:
        """The scaled residual (2 n,), dM/dp, dM/dr and the partials of phi."""
        M, Mp, Mr = balance(p, r)
        phi, da, db = fischer_burmeister(p / p_scale, r)
        return np.concatenate([M / m_scale, phi]), Mp, Mr, da, db

    f, Mp, Mr, da, db = system(p, r)
    for _ in range(max_iterations):
        res = float(np.max(np.abs(f)))
        hist.residual.append(res)
        if res <= tol:
            return Solution(p, r, hist)
        J = sp.bmat(
            [
                [Mp / m_scale, Mr / m_scale],
                [sp.diags(da / p_scale), sp.diags(db)],
            ],
            format='csc',
        )
        try:
            dx = spla.splu(J).solve(-f)
        except RuntimeError as exc:  # exactly singular
            msg = f'Fischer-Burmeister Newton: singular Newton matrix (residual {res:.3g})'
            raise ConvergenceError(msg) from exc
        n = p.size
        merit = 0.5 * float(f @ f)
        lam = 1.0
        for _ in range(MAX_HALVINGS):
            p_new, r_new = p + lam * dx[:n], r + lam * dx[n:]
            f_new, Mp_new, Mr_new, da_new, db_new = system(p_new, r_new)
            if 0.5 * float(f_new @ f_new) <= (1.0 - 2.0 * ARMIJO * lam) * merit:
                break
            lam *= 0.5
        else:
            msg = f'Fischer-Burmeister Newton: no descent step (residual {res:.3g})'
            raise ConvergenceError(msg)
        hist.step.append(lam)
        p, r, f, Mp, Mr, da, db = p_new, r_new, f_new, Mp_new, Mr_new, da_new, db_new
    msg = (
        f'Fischer-Burmeister Newton did not converge in {max_iterations} updates '
        f'(residual {hist.residual[-1]:.3g}, tol {tol:g})'
    )
    raise ConvergenceError(msg)
