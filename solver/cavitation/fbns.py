"""Semismooth Newton on the Fischer-Burmeister reformulation of a complementarity system.

The mass balance ``M(p, r) = 0`` (n equations) and the complementarity of the pressure and
the cavity fraction, ``p >= 0, r >= 0, p r = 0``, are written as the 2 n equations

    M(p, r) = 0,     phi(p / p_s, r) = 0,     phi(a, b) = a + b - sqrt(a^2 + b^2),

(``phi = 0`` exactly when ``a >= 0, b >= 0, a b = 0``; ``p_s`` scales the pressure to the
size of ``r``). Newton's matrix takes the B-derivative of ``phi`` (at ``a = b = 0`` the
element ``1 - 1/sqrt(2)`` of both partials) and the step is damped by an Armijo line
search on ``|F|^2 / 2``. :func:`solve` factorises the whole bordered system at once
(sparse LU). :func:`reduction` eliminates one unknown of each node through its
complementarity row (the Schur reduction of Woloszynski et al. 2015): the step's linear
system then has one unknown a node, on the pattern of the mass balance alone.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, NamedTuple, TypeVar

import numba
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from solver.errors import ConvergenceError

Array = NDArray[np.float64]
Balance = Callable[[Array, Array], tuple[Array, sp.spmatrix, sp.spmatrix]]
"""``(p, r) -> (M, dM/dp, dM/dr)``: the mass balance (n,) and its two (n, n) Jacobians."""
Projection = Callable[[Array], Array]
"""``x -> x'``: a trial point of the line search moved back into the region the Newton
matrix was made for (the solution is a fixed point of it: it changes the path, not the
answer)."""

ARMIJO = 1e-4
"""Sufficient decrease of the merit function |F|^2 / 2 a damped step must give."""
MAX_HALVINGS = 30
CORNER = 1.0 - 1.0 / np.sqrt(2.0)
"""Both partials of phi at the corner a = b = 0 (an element of its B-derivative)."""


def fischer_burmeister(a: Array, b: Array) -> tuple[Array, Array, Array]:
    """``phi(a, b) = a + b - sqrt(a^2 + b^2)`` and its partials ``(phi, dphi/da, dphi/db)``,
    elementwise; at ``a = b = 0`` both partials are :data:`CORNER`."""
    A, B = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if A.shape != B.shape:
        A, B = np.broadcast_arrays(A, B)
    A, B = np.ascontiguousarray(A), np.ascontiguousarray(B)
    phi, da, db = np.empty(A.shape), np.empty(A.shape), np.empty(A.shape)
    _fischer_burmeister(A.ravel(), B.ravel(), phi.ravel(), da.ravel(), db.ravel(), CORNER)
    return phi, da, db


@numba.njit(cache=True, nogil=True)
def _fischer_burmeister(
    a: Array, b: Array, phi: Array, da: Array, db: Array, corner: float
) -> None:  # pragma: no cover - compiled
    """:func:`fischer_burmeister` into ``phi``, ``da``, ``db`` (all (n,))."""
    for q in range(a.size):
        rho = math.hypot(a[q], b[q])
        phi[q] = a[q] + b[q] - rho
        if rho == 0.0:
            da[q], db[q] = corner, corner
        else:
            da[q], db[q] = 1.0 - a[q] / rho, 1.0 - b[q] / rho


class Reduction(NamedTuple):
    """The complementarity rows ``(da / p_s) dp + db dr = -phi`` solved for one unknown of
    each node: the other's step is ``dp = S_p z + a_p``, ``dr = S_r z + a_r`` in the kept
    one ``z`` (the pressure where ``db >= da``, the cavity fraction elsewhere: the larger
    partial is at least ``1 - 1/sqrt(2)``, so nothing is divided by zero). All (n,)."""

    S_p: Array
    a_p: Array
    S_r: Array
    a_r: Array

    def steps(self, z: Array) -> tuple[Array, Array]:
        """``(dp, dr)`` of the kept unknowns' step ``z``."""
        return self.S_p * z + self.a_p, self.S_r * z + self.a_r


def reduction(phi: Array, da: Array, db: Array, p_scale: float) -> Reduction:
    """Eliminate one unknown of each node through its Fischer-Burmeister row (see
    :class:`Reduction`). A row ``A_p dp + A_r dr = b`` of the balance becomes
    ``(A_p S_p + A_r S_r) z = b - A_p a_p - A_r a_r``: the columns scaled, the pattern
    kept."""
    keep_p = db >= da
    one, zero = np.ones_like(phi), np.zeros_like(phi)
    safe_b, safe_a = np.where(keep_p, db, 1.0), np.where(keep_p, 1.0, da)
    S_p = np.where(keep_p, one, -p_scale * db / safe_a)
    a_p = np.where(keep_p, zero, -p_scale * phi / safe_a)
    S_r = np.where(keep_p, -da / p_scale / safe_b, one)
    a_r = np.where(keep_p, -phi / safe_b, zero)
    return Reduction(S_p, a_p, S_r, a_r)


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
    project: Callable[[Array, Array], Projection] | None = None,
    stall: float = 0.0,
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
    project : callable, optional
        ``(p, r) -> projection`` of the line search's trial points ``(p, r)`` stacked, made at
        each iterate (see :data:`Projection`).
    stall : float
        Where no damped step decreases the merit with the residual within ``stall`` times
        ``tol``, the iterate is taken as converged (the merit at the rows' round-off, as
        :data:`solver.cavitation.sphere.STALL_FACTOR` has it); 0: never.

    Raises
    ------
    ConvergenceError
        Not converged in ``max_iterations`` updates, a singular Newton matrix, or no damped
        step that decreases the merit.
    """
    n = np.asarray(p0).size
    x = np.concatenate([np.asarray(p0, dtype=float), np.asarray(r0, dtype=float)])
    hist = History()

    def system(x: Array) -> tuple[Array, sp.spmatrix, sp.spmatrix, Array, Array]:
        """The scaled residual (2 n,), dM/dp, dM/dr and the partials of phi at (p, r)."""
        p, r = x[:n], x[n:]
        M, Mp, Mr = balance(p, r)
        phi, da, db = fischer_burmeister(p / p_scale, r)
        return np.concatenate([M / m_scale, phi]), Mp, Mr, da, db

    f, Mp, Mr, da, db = system(x)
    for _ in range(max_iterations):
        res = float(np.max(np.abs(f)))
        hist.residual.append(res)
        if res <= tol:
            return Solution(x[:n].copy(), x[n:].copy(), hist)
        J = sp.bmat(
            [
                [Mp / m_scale, Mr / m_scale],
                [sp.diags(da / p_scale), sp.diags(db)],
            ],
            format='csc',
        )
        try:
            x, lam, (f, Mp, Mr, da, db) = damped_update(
                direction(J, f, 'Fischer-Burmeister Newton', res),
                f,
                x,
                system,
                'Fischer-Burmeister Newton',
                res,
                None if project is None else project(x[:n], x[n:]),
            )
        except ConvergenceError:
            if res <= stall * tol:
                return Solution(x[:n].copy(), x[n:].copy(), hist)
            raise
        hist.step.append(lam)
    msg = (
        f'Fischer-Burmeister Newton did not converge in {max_iterations} updates '
        f'(residual {hist.residual[-1]:.3g}, tol {tol:g})'
    )
    raise ConvergenceError(msg)


System = TypeVar('System', bound=tuple[Any, ...])


def direction(J: sp.csc_matrix, f: Array, label: str, residual: float) -> Array:
    """The Newton step ``J dx = -f`` (sparse LU).

    Raises
    ------
    ConvergenceError
        ``J`` is singular (named by ``label``, with the current ``residual``).
    """
    try:
        return spla.splu(J).solve(-f)  # type: ignore[no-any-return]
    except RuntimeError as exc:  # exactly singular
        msg = f'{label}: singular Newton matrix (residual {residual:.3g})'
        raise ConvergenceError(msg) from exc


def damped_update(
    dx: Array,
    f: Array,
    x: Array,
    system: Callable[[Array], System],
    label: str,
    residual: float,
    project: Projection | None = None,
) -> tuple[Array, float, System]:
    """The Newton step ``dx`` from ``x`` (of the residual ``f``), damped by the Armijo
    line search on ``|f|^2 / 2``: the new point, the damping factor and ``system`` there
    (whose first item is the residual). With ``project``, each trial point is projected by
    it before it is evaluated (see :data:`Projection`); where no projected point decreases
    the merit, the search goes again without the projection.

    Raises
    ------
    ConvergenceError
        No damped step decreases the merit (named by ``label``, with the current
        ``residual``).
    """
    if not np.all(np.isfinite(dx)):
        msg = f'{label}: the Newton step is not finite (residual {residual:.3g})'
        raise ConvergenceError(msg)
    merit = 0.5 * float(f @ f)
    lam = 1.0
    for _ in range(MAX_HALVINGS):
        x_new = x + lam * dx
        if project is not None:
            x_new = project(x_new)
        try:
            trial = system(x_new)
        except ZeroDivisionError:  # a trial point far outside the model's range
            lam *= 0.5
            continue
        f_new = trial[0]
        if (
            np.all(np.isfinite(f_new))
            and 0.5 * float(f_new @ f_new) <= (1.0 - 2.0 * ARMIJO * lam) * merit
        ):
            return x_new, lam, trial
        lam *= 0.5
    if project is not None:  # the bounds hold the step back: the plain step's search
        return damped_update(dx, f, x, system, label, residual)
    msg = f'{label}: no descent step (residual {residual:.3g})'
    raise ConvergenceError(msg)
