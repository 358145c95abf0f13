"""Nested Newton iterations of one time step: eqs. (38)-(39), (41)-(43).

* :func:`solve_pressure` - relaxed Newton on the fluid pressure for a given eccentricity,
  with cavitation projection (38) and the relaxation law (39).
* :func:`solve_reference` - the paper's inverse problem: an outer Newton on n with the
  forward-difference Jacobian (42), each evaluation a full :func:`solve_pressure`.
* :func:`solve_nested` - the same nesting with the exact load Jacobian: the load rows are
  bordered onto the Reynolds Jacobian, so dN/dn comes from the same sparse factorisation.
  The default algorithm (:mod:`solver.coupled`) falls back to it.

Convergence is judged on the total pressure p_t and on the load (docs/conventions.md, section 3): in
contact zones the fluid part p is weakly determined while p_t is fixed by the geometry.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from solver.errors import ConvergenceError
from solver.film import Kinematics, LocalState, geometric_gap, local_state
from solver.grid import Grid
from solver.linear import Factorization, factorize
from solver.parameters import Parameters
from solver.reynolds import (
    jacobian,
    jacobian_data,
    load,
    load_derivatives,
    residual,
    residual_d_dn,
)

Array = NDArray[np.float64]

MAX_HALVINGS = 12
"""Step halvings tried before a Newton update is given up."""
SWITCH_MARGIN = 1e-9
"""Relative (and, in Pa, absolute) step past the film/contact switch allowed in one update."""
TRIAL_ITERATIONS = 25
"""Newton iterations a line-search trial gets before its step is halved; near the solution
Newton converges in a handful, far from it the Delta_b switch can make it cycle."""
PRESSURE_FLOOR = 1.0
"""Pa per node: floor of the denominator of the p_t change, so a field near zero can
converge (a relative test on a vanishing field never does)."""


@dataclass
class History:
    """Convergence history of one step: one entry per Newton update."""

    pressure: list[float] = field(default_factory=list)
    """Relative change of p_t, sum|dp_t| / sum p_t (-)."""
    load: list[float] = field(default_factory=list)
    """Relative load error |N - N_ref| / |N_ref| (-), inverse problem only."""
    pressure_solves: int = 0
    """Linear solves with the Reynolds Jacobian."""
    factorizations: int = 0
    """Sparse LU factorisations of the Reynolds Jacobian (a solve may reuse one)."""


@dataclass
class Solution:
    """Converged pressure and local state of one step."""

    p: Array
    n: Array
    state: LocalState
    history: History


def relaxation(P: Parameters, n_norm: float) -> float:
    """Relaxation factor lambda_r(|n|) of eq. (39)."""
    if n_norm <= 1.0:
        return 1.0
    return float(1.0 - (1.0 - P.u_r) * (1.0 - np.exp(-(n_norm - 1.0) / P.tau_r)))


def relative_change(new: Array, old: Array) -> float:
    """``sum |new - old| / sum |old|`` of eq. (38), with :data:`PRESSURE_FLOOR`."""
    total = max(float(np.sum(np.abs(old))), PRESSURE_FLOOR * old.size)
    return float(np.sum(np.abs(new - old))) / total


def load_scale(P: Parameters, N_ref: Array) -> float:
    """Denominator of the relative load error ``|N - N_ref| / |N_ref|``, N: the load, or
    ``P.load_floor`` below it (a light or zero load is met to ``tol_N load_floor``)."""
    return max(float(np.linalg.norm(N_ref)), P.load_floor)


def holding_stiffness(P: Parameters, N_ref: Array) -> float:
    """The stiffness that holds a lightly loaded head where it was, N per unit n.

    Below ``P.load_floor`` the load's equation is ``N(p, n) + k (n - n_prev) = N_ref``
    with ``k = tol_N load_floor``: a head that carries (almost) nothing is free in the
    directions where the film and the contact resist no motion (cavitated, out of contact
    all round), and the load alone leaves its position undetermined there. The term picks
    the position nearest the last one and changes the load the head carries by at most
    the load tolerance ``tol_N load_floor`` for a step of up to a whole clearance. At and
    above the floor it is 0: the paper's equation, bit for bit.
    """
    if float(np.linalg.norm(N_ref)) < P.load_floor:
        return P.tol_N * P.load_floor
    return 0.0


def load_residual(
    P: Parameters, N: Array, N_ref: Array, n: Array, n_prev: Array, k: float | None = None
) -> Array:
    """The load rows' residual, N: ``N - N_ref`` for the load ``N`` the pressure carries at
    ``n``, with the holding term ``k (n - n_prev)`` of :func:`holding_stiffness` below the
    load floor (``k``, N per unit n, when the caller has it already)."""
    k = holding_stiffness(P, N_ref) if k is None else k
    F = N - N_ref
    return F + k * (n - n_prev) if k else F


def eccentricity_step(S: Array, rhs: Array) -> Array:
    """The eccentricity update ``dn`` of the load rows ``S dn = rhs`` (S: (3, 3), N per unit
    n, the load's sensitivity with the pressure rows eliminated; rhs: (3,), N).

    Where ``S`` is singular (a head that touches the cup at one node and carries no fluid
    pressure, as when a load returns after an unloaded spell: only the contact normal
    resists), the minimum-norm least-squares step: the head moves along the directions
    that carry load and not along the ones that do not.
    """
    try:
        dn = np.linalg.solve(S, rhs)
    except np.linalg.LinAlgError:
        dn = np.full(3, np.nan)
    if not np.all(np.isfinite(dn)):
        dn = np.linalg.lstsq(S, rhs, rcond=None)[0]
    return np.asarray(dn, dtype=float)


class StepProblem:
    """Everything fixed during one time step: grid, wear, previous rho h, kinematics."""

    def __init__(
        self,
        P: Parameters,
        grid: Grid,
        u_w: Array,
        u_t_prev: Array,
        n_prev: Array,
        omega: Array,
        dt: float,
    ) -> None:
        self.P, self.grid, self.u_w, self.u_t_prev = P, grid, u_w, u_t_prev
        self.n_prev, self.omega, self.dt = n_prev, omega, dt
        self.R = P.cup_radius
        self.relax = P.algorithm == 'reference'
        """Apply the paper's relaxation law (39); the coupled scheme takes full Newton
        steps under the same safeguards."""

    def evaluate(self, p: Array, n: Array) -> LocalState:
        return local_state(
            self.P, self.grid, p, self.u_w, Kinematics(n, self.n_prev, self.omega, self.dt)
        )

    def residual(self, p: Array, st: LocalState) -> Array:
        return residual(self.grid, self.R, self.dt, st, p, self.u_t_prev)

    def jacobian(self, p: Array, st: LocalState) -> sp.csc_matrix:
        """The Reynolds Jacobian as a matrix (CSC, the unknowns' order)."""
        return jacobian(self.grid, self.R, self.dt, st, p)

    def factorize(self, p: Array, st: LocalState) -> Factorization:
        """Sparse LU of the Reynolds Jacobian at (p, st)."""
        return factorize(self.grid, jacobian_data(self.grid, self.R, self.dt, st, p))

    def load(self, st: LocalState) -> Array:
        return load(self.grid, self.R, st.p_t)

    def load_error(self, st: LocalState, n: Array, N_ref: Array) -> Array:
        """The load rows' residual at ``n``, N: ``N(p, n) - N_ref``, with the holding
        term of :func:`holding_stiffness` below the load floor."""
        return load_residual(self.P, self.load(st), N_ref, n, self.n_prev)

    def with_interior(
        self, p: Array, values: Array, st: LocalState | None = None, n: Array | None = None
    ) -> Array:
        """``p`` with its interior replaced by ``values`` (flat), projected onto
        ``0 <= p <= pressure_cap`` (cavitation (38) and the overflow guard).

        With the current state ``st``, a node in contact moves at most just past its
        switch point, the pressure ``(Delta_b - h_g - u_w) / k_d`` at which the film opens
        (there p_t equals it): the fluid pressure, weakly determined while h is pinned at
        Delta_b, would otherwise jump across the switch and back. Past it, the next
        iteration sees the film linearisation. When the update also moves the eccentricity
        to ``n``, the switch point is the one of the new rigid gap ``h_g(n)``; the old one
        would hold the node in contact.
        """
        out = p.copy()
        I = (slice(1, -1), slice(1, -1))
        inner = values.reshape(out[I].shape)
        if st is not None:
            opens = st.p_t[I] if n is None else switch_points(self.P, self.grid, self.u_w, n)
            inner = held_at_switch(inner, st.film[I], opens)
        out[1:-1, 1:-1] = np.clip(inner, 0.0, self.P.pressure_cap)
        return out


def switch_points(P: Parameters, grid: Grid, u_w: Array, n: Array) -> Array:
    """(nt-2, np-2) the fluid pressure at which each interior node's film opens at the
    eccentricity ``n``: ``(Delta_b - h_g(n) - u_w) / k_d``, at least 0, Pa."""
    I = (slice(1, -1), slice(1, -1))
    h_rigid = geometric_gap(P, grid, n)[I] + u_w[I]
    return np.maximum((P.boundary_layer - h_rigid) / P.k_d, 0.0)


def held_at_switch(values: Array, film: NDArray[np.bool_], switch: Array) -> Array:
    """``values`` (Pa) with each node not in ``film`` at most just past its ``switch``
    point (:data:`SWITCH_MARGIN`); all three of one shape."""
    limit = switch * (1.0 + SWITCH_MARGIN) + SWITCH_MARGIN
    out: Array = np.where(film, values, np.minimum(values, limit))
    return out


def solve_pressure(
    prob: StepProblem,
    n: Array,
    p0: Array,
    history: History | None = None,
    max_iterations: int | None = None,
) -> Solution:
    """Relaxed Newton (38) on the fluid pressure at fixed eccentricity ``n``.

    The update is projected onto p >= 0 (cavitation). Three safeguards the paper does not
    state, all below its relaxation lambda_r (39):

    * while an update would leave a non-finite state or reach
      ``Parameters.pressure_cap``, the step is halved (squeeze-dominated start-up);
    * where the Delta_b switch makes the Jacobian jump, Newton can cycle between the
      film and the contact linearisation: when the p_t change grows for two updates in a
      row, the next step is halved (down to ``lambda_r / 2**MAX_HALVINGS``); it grows back
      by 2 after each decrease. Convergence is judged on the change scaled back to
      ``lambda_r``, so a damped step cannot pass for a converged one;
    * an update that moves nodes between film and contact is never the last: hundreds of
      nodes can switch while sum p_t hardly moves (p_t is continuous at the switch), and
      the solution is not converged until the contact set has settled.
    """
    P = prob.P
    hist = history if history is not None else History()
    lam_r = relaxation(P, float(np.linalg.norm(n))) if prob.relax else 1.0
    lam_min = lam_r / 2.0**MAX_HALVINGS
    cap = P.pressure_cap
    p = p0
    st = prob.evaluate(p, n)
    lam = lam_r
    history_res: list[float] = []
    limit = max_iterations or P.max_pressure_iterations
    for _ in range(limit):
        dp = prob.factorize(p, st).solve(-prob.residual(p, st))
        hist.pressure_solves += 1
        hist.factorizations += 1
        for _ in range(MAX_HALVINGS):
            p_new = prob.with_interior(p, p[1:-1, 1:-1].ravel() + lam * dp, st)
            st_new = prob.evaluate(p_new, n)
            if np.max(p_new) < cap and np.all(np.isfinite(st_new.coeffs.f)):
                break
            lam *= 0.5
        res = relative_change(st_new.p_t, st.p_t) * lam_r / lam
        settled = np.array_equal(st_new.film, st.film)
        hist.pressure.append(res)
        p, st = p_new, st_new
        if res <= P.tol_p and settled:
            return Solution(p, n, st, hist)
        history_res.append(res)
        growing = len(history_res) >= 3 and history_res[-1] > history_res[-2] > history_res[-3]
        lam = max(lam * 0.5, lam_min) if growing else min(lam * 2.0, lam_r)
    msg = (
        f'pressure Newton did not converge in {limit} iterations at '
        f'n = {np.array2string(n, precision=5)} (last change {hist.pressure[-1]:.3g}, '
        f'tol_p {P.tol_p:g})'
    )
    raise ConvergenceError(msg)


def _try_pressure(prob: StepProblem, n: Array, p0: Array, hist: History) -> Solution | None:
    """A trial solve for a line search: given up after :data:`TRIAL_ITERATIONS` (or 5x
    that with the paper's relaxation, whose convergence is linear)."""
    limit = TRIAL_ITERATIONS * (5 if prob.relax else 1)
    try:
        return solve_pressure(prob, n, p0, hist, min(limit, prob.P.max_pressure_iterations))
    except ConvergenceError:
        return None


def _first_solution(
    prob: StepProblem, trials: tuple[Array, ...], p0: Array, hist: History
) -> Solution:
    """Pressure solution at the first trial eccentricity whose pressure solve converges."""
    for n in trials[:-1]:
        sol = _try_pressure(prob, np.array(n, dtype=float), p0, hist)
        if sol is not None:
            return sol
    return solve_pressure(prob, np.array(trials[-1], dtype=float), p0, hist)


Direction = Callable[[Solution, Array, History], tuple[Array, Callable[[Array], Array]]]
"""Outer Newton direction: ``(sol, F, hist) -> (dn, predict)``, where ``predict(dn)`` gives
the starting pressure of the trial solve at ``n + dn``."""


def _outer_newton(
    prob: StepProblem,
    N_ref: Array,
    trials: tuple[Array, ...],
    p0: Array,
    direction: Direction,
    hist: History,
) -> Solution:
    """Newton on the eccentricity (43) until the load error is within ``tol_N``.

    The step ``dn`` of ``direction`` is halved while the trial pressure solve fails or the
    load error grows (at most ``MAX_HALVINGS`` times).
    """
    P = prob.P
    scale = load_scale(P, N_ref)
    sol = _first_solution(prob, trials, p0, hist)
    F = prob.load_error(sol.state, sol.n, N_ref)
    hist.load.append(float(np.linalg.norm(F)) / scale)
    for _ in range(P.max_load_iterations):
        if hist.load[-1] <= P.tol_N:
            sol.history = hist
            return sol
        dn, predict = direction(sol, F, hist)
        for _ in range(MAX_HALVINGS):
            trial = _try_pressure(prob, sol.n + dn, predict(dn), hist)
            if trial is not None:
                F_trial = prob.load_error(trial.state, trial.n, N_ref)
                if np.linalg.norm(F_trial) < np.linalg.norm(F):
                    break
            dn = 0.5 * dn
        else:
            msg = (
                f'eccentricity Newton found no descent step at n = {sol.n} '
                f'(load error {hist.load[-1]:.3g})'
            )
            raise ConvergenceError(msg)
        sol, F = trial, F_trial
        hist.load.append(float(np.linalg.norm(F)) / scale)
    msg = (
        f'eccentricity Newton did not converge in {P.max_load_iterations} iterations '
        f'(load error {hist.load[-1]:.3g}, tol_N {P.tol_N:g})'
    )
    raise ConvergenceError(msg)


def solve_reference(
    prob: StepProblem, N_ref: Array, trials: tuple[Array, ...], p0: Array
) -> Solution:
    """The paper's nested Newton (41)-(43) with the forward-difference Jacobian (42).

    ``trials`` are trial eccentricities n^(0), tried in order until a pressure solve
    converges. Each outer iteration runs three extra nonlinear pressure solves.
    """
    P = prob.P

    def direction(sol: Solution, F: Array, hist: History) -> tuple[Array, Callable[[Array], Array]]:
        n = sol.n
        J_F = np.empty((3, 3))
        for j in range(3):
            # (42) perturbs n_j by eps n_j; for a small component that increment drowns in
            # the noise of the inner solve, so it is eps max(|n_j|, 1): the same as (42)
            # wherever |n_j| >= 1 (the loaded direction).
            step = P.eps_jacobian * max(abs(n[j]), 1.0) * (1.0 if n[j] >= 0 else -1.0)
            n_j = n.copy()
            n_j[j] += step
            sol_j = solve_pressure(prob, n_j, sol.p, hist)
            J_F[:, j] = (prob.load_error(sol_j.state, n_j, N_ref) - F) / step
        return np.asarray(-np.linalg.solve(J_F, F), dtype=float), lambda dn: sol.p

    return _outer_newton(prob, N_ref, trials, p0, direction, History())


def solve_nested(
    prob: StepProblem,
    N_ref: Array,
    trials: tuple[Array, ...],
    p0: Array,
    history: History | None = None,
) -> Solution:
    """Newton on n with the exact load Jacobian from the Reynolds factorisation.

    At a converged pressure ``R(p, n) = 0`` the implicit-function theorem gives
    ``dF/dn = dN/dn - dN/dp J_pp^-1 dR/dn`` (the load rows bordered onto the Reynolds
    Jacobian, reduced by its Schur complement): one sparse factorisation with three right
    sides replaces the three extra nonlinear solves of eq. (42). The same solves give the
    first-order pressure change ``-J_pp^-1 dR/dn dn``, used to predict the next pressure so
    that the inner Newton starts close.
    """
    grid = prob.grid

    def direction(sol: Solution, F: Array, hist: History) -> tuple[Array, Callable[[Array], Array]]:
        st, p = sol.state, sol.p
        X = prob.factorize(p, st).solve(residual_d_dn(grid, prob.R, prob.dt, st, p))
        hist.pressure_solves += 1
        hist.factorizations += 1
        dN_dp, dN_dn = load_derivatives(grid, prob.R, st)
        dN_dn = dN_dn + holding_stiffness(prob.P, N_ref) * np.eye(3)
        dn = eccentricity_step(dN_dn - dN_dp @ X, -F)
        return dn, lambda step: prob.with_interior(p, p[1:-1, 1:-1].ravel() - X @ step)

    return _outer_newton(
        prob, N_ref, trials, p0, direction, history if history is not None else History()
    )
