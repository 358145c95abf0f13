"""The cavitation condition of a solver, chosen once when it is built.

Two implementations of :class:`Condition`: :class:`PaperCondition`, the paper's (38) (the
pressure projected onto p >= 0 at every update, the film content rho h), and
:class:`MassConserving`, the Jakobsson-Floberg-Olsson condition (p >= 0, cavity fraction
r >= 0, p r = 0, the content rho h (1 - r); :mod:`solver.cavitation.sphere`). Everything a
step does differently under the two lives here: the step itself, what the cycle predictor
remembers and starts from, the content a state carries, BDF2's old level, and how the
periodic solve mixes and measures contents. :func:`condition_for` is the one chooser.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple, Protocol

import numpy as np
from numpy.typing import NDArray

from solver import coupled, predictor
from solver.cavitation import sphere
from solver.cavitation.fbns import History as FBHistory
from solver.closed_form import dry_position
from solver.errors import ConvergenceError
from solver.film import Kinematics, LocalState
from solver.newton import History, Solution, StepProblem, solve_pressure, solve_reference
from solver.parameters import Cavitation, Parameters
from solver.state import SolverState

Array = NDArray[np.float64]

JFO_TOL = 1e-9
"""Tolerance of the mass-conserving step's scaled rows and complementarity (its load to
``tol_N``)."""
BDF2_KEEP = 0.5
"""Mass-conserving BDF2 takes its second-order step at a node only where its old level keeps
at least this share of the last content (:func:`bdf2_fallback`)."""

StartOf = Callable[[SolverState, Array, Array, float], predictor.Start]
"""The solver's start of a step: ``(state, N_ref, omega, dt) -> Start``."""


class Step(NamedTuple):
    """What one step of a condition gives the solver."""

    solution: Solution
    cavity: Array
    """(nt, np) the cavity fraction; empty under the paper's condition."""
    start: predictor.Start | None
    """The step's start (None for the forward problem and the nested algorithm)."""


class Condition(Protocol):
    """What the two cavitation conditions do differently."""

    name: Cavitation

    def empty_cavity(self, shape: tuple[int, int]) -> Array:
        """The cavity fraction of a state before the first step."""
        ...

    def field(self, p: Array, r: Array) -> Array:
        """What the cycle predictor remembers of a step's answer and starts from, Pa."""
        ...

    def field_floor(self) -> float:
        """The lowest value a remembered field may take, Pa."""
        ...

    def rate_start(self, P: Parameters, s: SolverState, r: Array, dt: float) -> Array:
        """The start of a step of ``dt`` s from ``s`` where no earlier cycle matches, as a
        :meth:`field` (``r``: the cavity fraction of ``s`` on the grid)."""
        ...

    def content(self, state: LocalState, r: Array) -> Array:
        """The film content a state carries, kg/m^2."""
        ...

    def bdf2_old(self, a0: float, y_k: Array, y_old: Array) -> tuple[Array | None, Array]:
        """BDF2's old level of the content and the content's weight in each node's time
        derivative (None: 1 everywhere)."""
        ...

    def mixed_content(self, P: Parameters, content: Array) -> Array:
        """A content that the periodic solve's mixing made, projected onto what a state of
        this condition can hold."""
        ...

    def metric_content(self, P: Parameters, content: Array) -> Array:
        """The content as the periodic solve's metric counts it."""
        ...

    def step(
        self,
        P: Parameters,
        prob: StepProblem,
        s: SolverState,
        r: Array,
        w: Array,
        dt: float,
        N_ref: Array | None,
        n_target: Array | None,
        start_of: StartOf,
        weight: Array | None,
    ) -> Step:
        """One step of ``prob`` from ``s`` (cavity fraction ``r`` on the grid) to the load
        ``N_ref`` (inverse problem) or the eccentricity ``n_target`` (forward), with the
        angular velocity ``w``; ``dt`` is the step's length (``prob.dt`` is BDF2's scaled
        one)."""
        ...


def signed(p: Array, r: Array) -> Array:
    """The fluid pressure ``p`` (Pa) and the cavity fraction ``r`` of the mass-conserving
    condition in one field, ``p - PRESSURE_SCALE r`` (Pa): the complementarity makes at
    most one of them non-zero at a node, so the field holds both, and the cycle predictor
    starts both from it (:func:`unsigned`). A start of p from the gait's last cycle with
    the cavity of the last step violates the complementarity wherever the cavity has moved
    since (a first residual of 0.1 against 1e-9 to reach)."""
    return p - sphere.PRESSURE_SCALE * r


def unsigned(q: Array) -> tuple[Array, Array]:
    """``(p, r)`` of a field of :func:`signed` (r clipped to [0, 1])."""
    return np.maximum(q, 0.0), np.clip(-q / sphere.PRESSURE_SCALE, 0.0, 1.0)


def bdf2_fallback(a0: float, y_k: Array, y_old: Array) -> tuple[Array, Array]:
    """The local backward-Euler fall-back of mass-conserving BDF2: per node, the weight of
    the content in its time derivative and the level it starts from.

    The BDF2 derivative ``a0 (y - y_old) / dt`` extrapolates the content's fall: where a
    film drains or a cavity arrives, ``y_old = c1 y_k - c2 y_(k-1)`` goes below the last
    content ``y_k`` and below zero, and no film fraction in [0, 1] then balances the node's
    fluid (the Newton stalls). Where ``y_old < BDF2_KEEP y_k`` the node takes the
    backward-Euler derivative ``(y - y_k) / dt`` instead, written in the BDF2 form of the
    step, ``a0 (w y - b) / dt`` with ``w = 1 / a0`` and ``b = y_k / a0``; elsewhere ``w =
    1`` and ``b = y_old``. Both (nt, np)."""
    fall = y_old < BDF2_KEEP * y_k
    return np.where(fall, 1.0 / a0, 1.0), np.where(fall, y_k / a0, y_old)


class PaperCondition:
    """The paper's (38): ``p = max(q, 0)`` at every update, the content rho h."""

    name: Cavitation = 'reynolds'

    def empty_cavity(self, shape: tuple[int, int]) -> Array:
        return np.zeros(0)

    def field(self, p: Array, r: Array) -> Array:
        return p

    def field_floor(self) -> float:
        return 0.0

    def rate_start(self, P: Parameters, s: SolverState, r: Array, dt: float) -> Array:
        return np.clip(s.pressure + s.pressure_rate * dt, 0.0, P.pressure_cap)

    def content(self, state: LocalState, r: Array) -> Array:
        return state.coeffs.u_t

    def bdf2_old(self, a0: float, y_k: Array, y_old: Array) -> tuple[Array | None, Array]:
        return None, y_old

    def mixed_content(self, P: Parameters, content: Array) -> Array:
        # the film is never thinner than the contact's
        return np.maximum(content, P.rho_0 * P.boundary_layer)

    def metric_content(self, P: Parameters, content: Array) -> Array:
        return content

    def step(
        self,
        P: Parameters,
        prob: StepProblem,
        s: SolverState,
        r: Array,
        w: Array,
        dt: float,
        N_ref: Array | None,
        n_target: Array | None,
        start_of: StartOf,
        weight: Array | None,
    ) -> Step:
        empty = np.zeros(0)
        if N_ref is None:
            assert n_target is not None
            return Step(solve_pressure(prob, n_target, s.pressure, History()), empty, None)
        if P.algorithm == 'reference':
            trials = predictor.rate_trials(s, dt)
            return Step(solve_reference(prob, N_ref, trials, s.pressure), empty, None)
        start = start_of(s, N_ref, w, dt)
        sol = coupled.solve_coupled(prob, N_ref, start.trials, s.pressure, start.pressure)
        return Step(sol, empty, start)


class MassConserving:
    """The Jakobsson-Floberg-Olsson condition: p >= 0, r >= 0, p r = 0, the content
    rho h (1 - r) (:mod:`solver.cavitation.sphere`)."""

    name: Cavitation = 'jfo'

    def empty_cavity(self, shape: tuple[int, int]) -> Array:
        return np.zeros(shape)

    def field(self, p: Array, r: Array) -> Array:
        return signed(p, r)

    def field_floor(self) -> float:
        return -sphere.PRESSURE_SCALE

    def rate_start(self, P: Parameters, s: SolverState, r: Array, dt: float) -> Array:
        # p and r where they were: extrapolating p by its rate, with r held, puts pressure
        # where the cavity is moving in (subject01 from rest on the default setting: 21.6
        # Newton updates a sample with the extrapolation, 15.4 without)
        return signed(s.pressure, r)

    def content(self, state: LocalState, r: Array) -> Array:
        return sphere.content(state, r)

    def bdf2_old(self, a0: float, y_k: Array, y_old: Array) -> tuple[Array | None, Array]:
        return bdf2_fallback(a0, y_k, y_old)

    def mixed_content(self, P: Parameters, content: Array) -> Array:
        # a cavity's content is far below a film of Delta_b: a floor would put fluid into
        # the cavity at every mixed cycle
        return content

    def metric_content(self, P: Parameters, content: Array) -> Array:
        # the nearly empty nodes of a cavity, whose content changes by factors from cycle
        # to cycle, count as a film of Delta_b
        return np.maximum(content, P.rho_0 * P.boundary_layer)

    def step(
        self,
        P: Parameters,
        prob: StepProblem,
        s: SolverState,
        r: Array,
        w: Array,
        dt: float,
        N_ref: Array | None,
        n_target: Array | None,
        start_of: StartOf,
        weight: Array | None,
    ) -> Step:
        g = prob.grid
        if N_ref is None:
            assert n_target is not None
            kin = Kinematics(n_target, prob.n_prev, w, prob.dt)
            p, r_new, st, fb = sphere.solve_pressure(
                P, g, s.wear_depth, kin, prob.u_t_prev, s.pressure, r, tol=JFO_TOL
            )
            return Step(_solution(p, np.asarray(n_target, dtype=float), st, fb), r_new, None)
        start = start_of(s, N_ref, w, dt)
        p0, r0 = unsigned(start.pressure)
        # the predicted eccentricity, then (made only when that fails) the dry contact of
        # the load: the head where the contact alone carries it (a load that returns after
        # an unloaded spell finds the head off the wall, where the film resists its motion
        # in one direction only and the Newton from the prediction can stall)
        trials: tuple[Callable[[], Array], ...] = (
            lambda: start.trials[0],
            lambda: dry_position(P, N_ref),
        )
        for i, trial in enumerate(trials):
            n0 = trial()
            try:
                p, r_new, n, st, fb = sphere.solve_step(
                    P,
                    g,
                    s.wear_depth,
                    prob.n_prev,
                    w,
                    prob.dt,
                    prob.u_t_prev,
                    N_ref,
                    p0,
                    r0,
                    n0,
                    tol=JFO_TOL,
                    weight=weight,
                )
                break
            except ConvergenceError:
                if i == len(trials) - 1:
                    raise
        return Step(_solution(p, n, st, fb), r_new, start)


def _solution(p: Array, n: Array, st: LocalState, fb: FBHistory) -> Solution:
    """A mass-conserving step's answer in the solver's form (each update a factorisation)."""
    updates = len(fb.residual) - 1
    hist = History(
        pressure=list(fb.residual), load=[], pressure_solves=updates, factorizations=updates
    )
    return Solution(p, n, st, hist)


CONDITIONS: dict[Cavitation, Condition] = {
    'reynolds': PaperCondition(),
    'jfo': MassConserving(),
}
"""One condition per name of :data:`solver.parameters.CAVITATIONS`."""


def condition_for(P: Parameters) -> Condition:
    """The cavitation condition of ``P`` (``Parameters.cavitation``, validated there)."""
    return CONDITIONS[P.cavitation]
