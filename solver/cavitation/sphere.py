"""The mass-conserving steps on the sphere: a semismooth Newton on the rows of
:mod:`solver.cavitation.rows` with the complementarity of the fluid pressure and the cavity
fraction.

:func:`solve_pressure` solves one step at a fixed eccentricity (the forward problem),
:func:`solve_step` one step of the inverse problem (the eccentricity that carries a load),
both with one unknown a node (:func:`reduced_direction`). The solver takes its steps through
:class:`solver.cavitation.condition.MassConserving`. The rows and their derivatives are
re-exported here under their names (``sphere.rows``, ``sphere.jacobians``, ...).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from solver.cavitation.fbns import (
    History,
    Projection,
    damped_update,
    fischer_burmeister,
)
from solver.cavitation.fbns import solve as fb_solve
from solver.cavitation.reduced import assemble, project
from solver.cavitation.rows import content as content
from solver.cavitation.rows import fluid_mass as fluid_mass
from solver.cavitation.rows import jacobians as jacobians
from solver.cavitation.rows import rim_inflow as rim_inflow
from solver.cavitation.rows import rows as rows
from solver.cavitation.rows import rows_d_dn as rows_d_dn
from solver.cavitation.rows import stencils as stencils
from solver.cavitation.rows import weighted as weighted
from solver.errors import ConvergenceError
from solver.film import Kinematics, LocalState, local_state
from solver.grid import Grid
from solver.linear import factorize
from solver.newton import (
    eccentricity_step,
    held_at_switch,
    holding_stiffness,
    load_residual,
    load_scale,
    switch_points,
)
from solver.parameters import Parameters
from solver.reynolds import load, load_derivatives
from solver.reynolds import load_weights as reynolds_load_weights

Array = NDArray[np.float64]

STALL_FACTOR = 10.0
"""A step whose Newton update finds no descent with its rows within this factor of the
tolerance (and its load met) is taken as converged: the merit is then at the rows' round-off,
which a worn cup raises (its far gap is several clearances, and the Poiseuille terms grow as
its cube against the content's scale)."""


def reduced_direction(
    grid: Grid,
    Jp: Array,
    Jr: Array,
    Mn: Array,
    Np: Array,
    Nn: Array,
    M: Array,
    phi: Array,
    F: Array,
    da: Array,
    db: Array,
) -> Array:
    """The Newton step of the bordered mass-conserving system, solved with one unknown a
    node (:func:`solver.cavitation.fbns.reduction`, assembled by
    :func:`solver.cavitation.reduced.assemble`) on the grid's 5-point pattern and its
    factorisation (:func:`solver.linear.factorize`), the load rows by their Schur
    complement as in :mod:`solver.coupled`. The same step as the whole system's, to
    round-off.

    Parameters
    ----------
    Jp, Jr : (5, nt-2, np-2) arrays
        :func:`stencils` (kg/s/Pa, kg/s).
    Mn : (m, 3) array
        :func:`rows_d_dn`, kg/s.
    Np : (3, m) array
        ``dN/dp``, N/Pa.
    Nn : (3, 3) array
        ``dN/dn``, N.
    M : (m,) array
        :func:`rows`, kg/s.
    phi, da, db : (m,) arrays
        The Fischer-Burmeister rows of ``p / PRESSURE_SCALE`` and ``r``, and their partials.
    F : (3,) array
        Load error, N.

    Returns
    -------
    (2 m + 3,) array
        ``(dp, dr, dn)``.

    Raises
    ------
    ConvergenceError
        The reduced matrix is exactly singular.
    """
    red, K, b = assemble(Jp, Jr, M, phi, da, db, PRESSURE_SCALE)
    try:
        factor = factorize(grid, K)
    except RuntimeError as exc:
        msg = 'mass-conserving step: singular reduced Newton matrix'
        raise ConvergenceError(msg) from exc
    X = factor.solve(np.column_stack([b, Mn]))
    z0, Zn = X[:, 0], X[:, 1:]
    NS = Np * red.S_p
    dn = eccentricity_step(Nn - NS @ Zn, -F - Np @ red.a_p - NS @ z0)
    dp, dr = red.steps(z0 - Zn @ dn)
    return np.concatenate([dp, dr, dn])


def solve_pressure(
    P: Parameters,
    grid: Grid,
    u_w: Array,
    kin: Kinematics,
    before: Array,
    p0: Array,
    r0: Array | None = None,
    tol: float = 1e-10,
) -> tuple[Array, Array, LocalState, History]:
    """The fluid pressure and cavity fraction of one step at the fixed eccentricity of
    ``kin`` (the forward problem), mass-conserving: :func:`rows` = 0 with ``p >= 0``,
    ``r >= 0``, ``p r = 0`` (:func:`solver.cavitation.fbns.solve`).

    Parameters
    ----------
    u_w : (nt, np) array
        Linear wear, m.
    before : (nt, np) array
        The film content at the start of the step, kg/m^2.
    p0 : (nt, np) array
        Starting pressure, Pa; its rim values are kept (p_0).
    r0 : (nt, np) array, optional
        Starting cavity fraction (default 0).

    Returns
    -------
    p, r : (nt, np) arrays
    state : LocalState
        The node coefficients at ``p``.
    history : History
    """
    R, dt = P.cup_radius, kin.dt
    inner = (slice(1, -1), slice(1, -1))
    r_start = np.zeros(grid.shape) if r0 is None else r0

    def full(p_in: Array, r_in: Array) -> tuple[Array, Array]:
        p, r = p0.copy(), np.zeros(grid.shape)
        p[inner] = p_in.reshape(p[inner].shape)
        r[inner] = r_in.reshape(r[inner].shape)
        return p, r

    def balance(p_in: Array, r_in: Array) -> tuple[Array, sp.spmatrix, sp.spmatrix]:
        p, r = full(p_in, r_in)
        st = local_state(P, grid, p, u_w, kin)
        Jp, Jr = jacobians(grid, R, dt, st, p, r)
        return rows(grid, R, dt, st, p, r, before), Jp, Jr

    m_scale = R * R * float(np.max(before)) / dt

    def project(p_in: Array, r_in: Array) -> Callable[[Array], Array]:
        p, _ = full(p_in, r_in)
        film = local_state(P, grid, p, u_w, kin).film[inner].ravel()
        switch = switch_points(P, grid, u_w, kin.n).ravel()
        size = p_in.size
        return lambda x: bounded(P, x, size, film, switch)

    sol = fb_solve(
        balance,
        p0[inner].ravel(),
        r_start[inner].ravel(),
        PRESSURE_SCALE,
        m_scale,
        tol=tol,
        project=project,
    )
    p, r = full(sol.p, sol.r)
    return p, r, local_state(P, grid, p, u_w, kin), sol.history


def bounded(P: Parameters, x: Array, m: int, film: NDArray[np.bool_], switch: Array) -> Array:
    """A trial point ``x`` (p, r and possibly n, stacked; ``m`` interior nodes each) moved
    into the bounds of the problem: ``0 <= p <= pressure_cap``, ``0 <= r <= 1``, and a node
    in contact (``film`` False at the iterate) at most just past its switch point ``switch``
    (Pa, flat; :func:`solver.newton.switch_points`), as the update of the paper's condition
    moves it (:meth:`solver.newton.StepProblem.with_interior`). Without it the semismooth Newton
    stalls at the contact edge: the Newton step moves a contact node's pressure, weakly
    determined while its gap is pinned at Delta_b, across the switch and back, and the line
    search takes steps of 1e-3..1e-4 for tens of updates (21 x 21, from rest: a step of the
    first cycle failed in 2, 4 and 8 substeps; with it four cycles run with no retry)."""
    out = x.copy()
    out[:m] = np.clip(held_at_switch(x[:m], film, switch), 0.0, P.pressure_cap)
    out[m : 2 * m] = np.clip(x[m : 2 * m], 0.0, 1.0)
    return out


PRESSURE_SCALE = 1e6
"""Pa: the pressure of the complementarity rows, the size of the loaded zone's film
pressure."""


Evaluation = tuple[Array, LocalState, Array, Array, Array]
""":meth:`StepSystem.evaluate` at a point ``x``: the scaled residual ``f`` (2 m + 3,), the
node coefficients, the partials ``da``, ``db`` (m,) of the Fischer-Burmeister rows and the
load error ``F`` (3,), N."""


@dataclass(frozen=True, eq=False)
class StepSystem:
    """The bordered mass-conserving system of one step of :func:`solve_step` at the points
    ``x = (p, r, n)``: the interior nodes' pressure (m,) Pa and cavity fraction (m,), and
    the eccentricity (3,). Built by :meth:`of`; the attributes are its arguments and the
    scales below.

    Attributes
    ----------
    m : int
        Interior nodes, ``grid.n_unknowns``.
    m_scale : float
        Scale of the rows, ``R^2 max(before) / dt``, kg/s.
    N_scale : float
        Scale of the load error (:func:`solver.newton.load_scale`), N.
    k_hold : float
        Holding stiffness (:func:`solver.newton.holding_stiffness`), N per unit n; 0 above
        the load floor.
    normals : (3, m) array
        The interior nodes' unit normals ``r_hat``.
    wear : (m,) array
        The interior nodes' linear wear, m.
    load_weights : (3, nt, np) array
        :func:`solver.reynolds.load_weights`, m^2.
    """

    inner: ClassVar[tuple[slice, slice]] = (slice(1, -1), slice(1, -1))
    """The interior nodes of an (nt, np) array."""

    P: Parameters
    grid: Grid
    u_w: Array
    n_prev: Array
    omega: Array
    dt: float
    before: Array
    N_ref: Array
    p0: Array
    weight: Array | None
    m: int
    m_scale: float
    N_scale: float
    k_hold: float
    normals: Array
    wear: Array
    load_weights: Array

    @classmethod
    def of(
        cls,
        P: Parameters,
        grid: Grid,
        u_w: Array,
        n_prev: Array,
        omega: Array,
        dt: float,
        before: Array,
        N_ref: Array,
        p0: Array,
        weight: Array | None,
    ) -> StepSystem:
        """The system of one step, with the arguments of :func:`solve_step` (``p0`` for its
        rim values, Pa) and its scales."""
        R = P.cup_radius
        m = grid.n_unknowns
        m_scale = R * R * float(np.max(before)) / dt
        N_scale = load_scale(P, N_ref)
        k_hold = holding_stiffness(P, N_ref)
        args = (P, grid, u_w, n_prev, omega, dt, before, N_ref, p0, weight)
        normals = grid.r_hat[:, 1:-1, 1:-1].reshape(3, -1)
        wear = np.ascontiguousarray(u_w[1:-1, 1:-1]).ravel()
        load_weights = reynolds_load_weights(grid, R)
        return cls(*args, m, m_scale, N_scale, k_hold, normals, wear, load_weights)

    def full(self, x: Array) -> tuple[Array, Array, Array]:
        """The point ``x`` (2 m + 3,) on the whole grid.

        Returns
        -------
        p, r : (nt, np) arrays
            Pressure, Pa (the rim values of ``p0``), and cavity fraction (0 on the rim).
        n : (3,) array
            Eccentricity (a view of ``x``).
        """
        m, inner = self.m, self.inner
        p, r = self.p0.copy(), np.zeros(self.grid.shape)
        p[inner] = x[:m].reshape(p[inner].shape)
        r[inner] = x[m : 2 * m].reshape(r[inner].shape)
        return p, r, x[2 * m :]

    def evaluate(self, x: Array) -> Evaluation:
        """The system at the point ``x`` (2 m + 3,): :data:`Evaluation`, whose ``f`` is the
        rows over ``m_scale``, the Fischer-Burmeister rows of ``p / PRESSURE_SCALE`` and
        ``r``, and the load error over ``N_scale``."""
        P, grid, m, R, dt = self.P, self.grid, self.m, self.P.cup_radius, self.dt
        p, r, n = self.full(x)
        st = local_state(P, grid, p, self.u_w, Kinematics(n, self.n_prev, self.omega, dt))
        phi, da, db = fischer_burmeister(x[:m] / PRESSURE_SCALE, x[m : 2 * m])
        F = load_residual(P, load(grid, R, st.p_t), self.N_ref, n, self.n_prev, self.k_hold)
        M = rows(grid, R, dt, weighted(st, self.weight), p, r, self.before)
        f = np.concatenate([M / self.m_scale, phi, F / self.N_scale])
        return f, st, da, db, F

    def errors(self, f: Array, F: Array) -> tuple[float, float]:
        """The convergence measures of an :data:`Evaluation`'s ``f`` (2 m + 3,) and ``F``
        (3,), N: the largest scaled row or Fischer-Burmeister row, and the relative load
        error ``|F| / N_scale`` (both dimensionless)."""
        res = float(np.max(np.abs(f[: 2 * self.m])))
        load_error = float(np.linalg.norm(F)) / self.N_scale
        return res, load_error

    def direction(
        self, p: Array, r: Array, f: Array, st: LocalState, da: Array, db: Array, F: Array
    ) -> Array:
        """The Newton step (2 m + 3,) at the point whose :meth:`full` is ``p``, ``r``
        (nt, np) and whose :data:`Evaluation` is ``f, st, da, db, F``
        (:func:`reduced_direction`, the load rows' derivative held by ``k_hold``).

        Raises
        ------
        ConvergenceError
            The reduced matrix is exactly singular.
        """
        grid, m, R, dt = self.grid, self.m, self.P.cup_radius, self.dt
        sw = weighted(st, self.weight)
        Jp, Jr = stencils(grid, R, dt, sw, p, r)
        Np, Nn = load_derivatives(grid, R, st, self.load_weights)
        Nn = Nn + self.k_hold * np.eye(3)
        Mn = rows_d_dn(grid, R, dt, sw, p, r)
        return reduced_direction(
            grid, Jp, Jr, Mn, Np, Nn, f[:m] * self.m_scale, f[m : 2 * m], F, da, db
        )

    def projection(self, st: LocalState) -> Projection:
        """The line search's projection (:func:`bounded`) of a trial point (2 m + 3,) from
        the iterate whose node coefficients are ``st``: its film nodes, and the switch
        points at the trial eccentricity."""
        P, normals, wear = self.P, self.normals, self.wear
        film = np.ascontiguousarray(st.film[self.inner]).ravel()
        return lambda y: project(P, y, film, normals, wear)


def load_tolerance(P: Parameters, tol: float, k_hold: float) -> float:
    """The tolerance of the relative load error of :func:`solve_step` (dimensionless), for
    the rows' tolerance ``tol`` and the holding stiffness ``k_hold`` (N per unit n):
    ``P.tol_N`` below the load floor (``k_hold`` nonzero), where the load's tolerance is
    the paper's condition's (an unloaded head is weakly held, and its position is worth no
    more digits than its load), else ``min(tol, P.tol_N)``."""
    return P.tol_N if k_hold else min(tol, P.tol_N)


def solve_step(
    P: Parameters,
    grid: Grid,
    u_w: Array,
    n_prev: Array,
    omega: Array,
    dt: float,
    before: Array,
    N_ref: Array,
    p0: Array,
    r0: Array,
    n0: Array,
    *,
    tol: float = 1e-10,
    max_iterations: int = 60,
    weight: Array | None = None,
) -> tuple[Array, Array, Array, LocalState, History]:
    """One step of the inverse problem, mass-conserving: the pressure, cavity fraction and
    eccentricity that satisfy :func:`rows` = 0, the complementarity of p and r, and carry
    the load ``N_ref`` (N, cup frame): one semismooth Newton on (p, r, n), the load rows (26)
    bordered on as in :mod:`solver.coupled`.

    ``weight`` (nt, np), if given, multiplies the content in each node's time derivative
    (:func:`weighted`): the rows become ``(w rho h (1 - r) - before) / dt + ...``, so that
    a node can take another step than the others (the local backward-Euler fall-back of
    BDF2, :func:`solver.cavitation.condition.bdf2_fallback`).

    Converged when the scaled rows, the Fischer-Burmeister rows and the relative load error
    are all at most ``tol`` (the load error at most ``P.tol_N``; below the load floor the
    load error to ``P.tol_N``, with the holding term of
    :func:`solver.newton.holding_stiffness`).

    Returns
    -------
    p, r : (nt, np) arrays
    n : (3,) array
    state : LocalState
    history : History

    Raises
    ------
    ConvergenceError
        No damped step decreases the merit, or not converged in ``max_iterations``.
    """
    inner = StepSystem.inner
    system = StepSystem.of(P, grid, u_w, n_prev, omega, dt, before, N_ref, p0, weight)
    tol_load = load_tolerance(P, tol, system.k_hold)
    x = np.concatenate([p0[inner].ravel(), r0[inner].ravel(), np.asarray(n0, dtype=float)])
    f, st, da, db, F = system.evaluate(x)
    hist = History()
    for _ in range(max_iterations):
        res, load_error = system.errors(f, F)
        hist.residual.append(max(res, load_error))
        p, r, n = system.full(x)
        if res <= tol and load_error <= tol_load:
            return p, r, n, st, hist
        dx = system.direction(p, r, f, st, da, db, F)
        project = system.projection(st)
        try:
            x, lam, (f, st, da, db, F) = damped_update(
                dx, f, x, system.evaluate, 'mass-conserving step', res, project
            )
        except ConvergenceError:
            if res <= STALL_FACTOR * tol and load_error <= tol_load:
                return p, r, n, st, hist  # at the rows' round-off: see STALL_FACTOR
            raise
        hist.step.append(lam)
    msg = (
        f'mass-conserving step did not converge in {max_iterations} updates '
        f'(residual {hist.residual[-1]:.3g})'
    )
    raise ConvergenceError(msg)
