"""The plateau case in motion: the contact swings along the cut and the sliding reciprocates.

The cut of :mod:`solver.cavitation.plateau` with the head's eccentricity turning to and fro,
so that the plateau's centre moves as ``x_c(t) = pi R / 2 + A sin(2 pi t / T)``, and the
sliding speed ``U(t) = U cos(2 pi t / T)``: the edges of the contact move over the cup and
each is in turn the inlet and the outlet, as on the sphere over a gait cycle. Marched by
backward Euler from the drained start on fixed nodes (even: the reference ladder) or on
nodes made again at every step about the contact's edges at that step
(:func:`solver.cavitation.refinement.dyadic`), the film content carried from one step's
nodes to the next's by :func:`solver.cavitation.refinement.remap` (to round-off the same
fluid). The time means of the loads and the wear integral over the march measure what a
treatment of the moving edge gets against the even ladder's limit.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from solver.cavitation.fbns import solve as fb_solve
from solver.cavitation.plateau import Cut, Plateau, edges
from solver.cavitation.refinement import control_bounds, dyadic, remap
from solver.cavitation.sphere import STALL_FACTOR
from solver.errors import ConvergenceError, ParameterError

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Swing:
    """The motion: the plateau's centre ``A`` m to either side over the period ``T`` s, the
    sliding speed the case's ``U`` times ``cos(2 pi t / T)``."""

    A: float = 0.5e-3
    T: float = 0.4

    def __post_init__(self) -> None:
        if not (self.A >= 0 and self.T > 0):
            msg = f'swing A = {self.A!r}, T = {self.T!r}: need A >= 0 and T > 0'
            raise ParameterError(msg)

    def shift(self, t: float) -> float:
        """How far the plateau's centre is from the cut's middle at ``t`` s, m."""
        return self.A * float(np.sin(2.0 * np.pi * t / self.T))

    def speed(self, case: Plateau, t: float) -> float:
        """The sliding speed at ``t`` s, m/s."""
        return case.U * float(np.cos(2.0 * np.pi * t / self.T))


@dataclass(frozen=True)
class Record:
    """What a swinging march gives (per unit width of the cut)."""

    fluid: float
    """The time mean of the load the fluid carries, N/m."""
    contact: float
    """The time mean of the load the contact carries, N/m."""
    wear: float
    """``sum dt |U| int (h / R_a)^-alpha_w p_t dx`` over the march: the wear of (13)
    without ``k_w0``, N (newtons a metre of the cut's width, times the metres slid)."""
    nodes: float
    """The mean number of nodes a step."""
    fluid_steps: Array
    """(steps,) the load the fluid carries at the end of each step, N/m."""
    fluid_error: float
    """The largest change of the fluid in the inner control volumes over a step that the
    inflow through the cut's ends does not account for, m^2: ``dt`` times the sum of the
    step's rows, within its Newton tolerance."""
    remap_error: float
    """The largest change of the fluid in the whole cut that carrying the content to a
    step's nodes made, m^2: the remap's round-off."""
    retries: int
    """The steps taken again as two half steps."""


Nodes = Callable[[float], Array]
"""The nodes of the step that ends at ``t`` s: (n,) ascending over ``[0, pi R]``."""


def even(case: Plateau, n: int) -> Nodes:
    """``n`` even nodes at every step."""
    x = np.linspace(0.0, np.pi * case.P.cup_radius, n)
    return lambda t: x


def refined(case: Plateau, swing: Swing, coarse: int, levels: int, reach: int = 4) -> Nodes:
    """:func:`solver.cavitation.refinement.dyadic` nodes about the plateau's ends at each
    step (:func:`solver.cavitation.plateau.edges`, moved with the centre)."""
    L = np.pi * case.P.cup_radius
    ends = np.array(edges(case))
    return lambda t: dyadic(L, coarse, levels, ends + swing.shift(t), reach)


@dataclass(frozen=True)
class _State:
    """The cut at the end of a step: its nodes, their control volumes' widths and, at them,
    the pressure, the cavity fraction and the film content, (n,) each with the ends."""

    x: Array
    w: Array
    p: Array
    r: Array
    content: Array


@dataclass
class _Sums:
    """The time integrals a march gathers over its steps."""

    fluid: float = 0.0
    contact: float = 0.0
    wear: float = 0.0
    error: float = 0.0
    remap_error: float = 0.0
    retries: int = 0


def _step(
    case: Plateau,
    swing: Swing,
    nodes: Nodes,
    state: _State,
    t: float,
    dt: float,
    sums: _Sums,
    options: tuple[float, int],
    halvings: int,
) -> _State:
    """The step of ``dt`` s that ends at ``t`` s, from ``state``, on the nodes at ``t``;
    where its Newton stalls, two half steps, each halved again where it stalls, down to
    ``halvings`` times."""
    P = case.P
    k, Db = P.k_d, P.boundary_layer
    tol, max_iterations = options
    x = nodes(t)
    if len(x) < 5 or np.any(np.diff(x) <= 0):
        msg = f'swinging march: the nodes at t = {t:.6g} s must ascend, at least 5'
        raise ParameterError(msg)
    before = remap(state.x, state.content, x)
    w = np.diff(control_bounds(x))
    held = float(np.sum(state.w * state.content))
    sums.remap_error = max(sums.remap_error, abs(float(np.sum(w * before)) - held))
    hg = case.gap(x - swing.shift(t))
    U = swing.speed(case, t)
    switch = np.maximum((Db - hg[1:-1]) / k, 0.0)
    cut = Cut(case, U, dt, np.diff(x), w, hg, switch, before[1:-1])
    try:
        sol = fb_solve(
            cut.balance,
            np.interp(x, state.x, state.p)[1:-1],
            np.clip(np.interp(x, state.x, state.r), 0.0, 1.0)[1:-1],
            1e6,
            0.5 * case.U * P.clearance,
            tol=tol,
            max_iterations=max_iterations,
            project=cut.project,
            stall=STALL_FACTOR,
        )
    except ConvergenceError:
        if halvings == 0:
            raise
        sums.retries += 1
        half = _step(case, swing, nodes, state, t - 0.5 * dt, 0.5 * dt, sums, options, halvings - 1)
        return _step(case, swing, nodes, half, t, 0.5 * dt, sums, options, halvings - 1)
    p, h, dh = cut.film(sol.p)
    r = np.concatenate([[0.0], sol.r, [0.0]])
    content = h * (1.0 - r)
    # the cut's fluid changes by what its two end faces let in
    q = cut.fluxes(p, h, dh, r)
    change = float(np.sum((w * (content - before))[1:-1]))
    sums.error = max(sums.error, abs(change - dt * (q[0] - q[-1])))
    p_c = np.maximum(0.0, Db - (hg + k * p)) / k
    sums.fluid += dt * float(np.sum(w * p))
    sums.contact += dt * float(np.sum(w * p_c))
    sums.wear += dt * abs(U) * float(np.sum(w * (h / P.roughness) ** (-P.alpha_w) * (p + p_c)))
    return _State(x, w, p, r, content)


def march(
    case: Plateau,
    swing: Swing,
    nodes: Nodes,
    dt: float,
    steps: int,
    tol: float = 1e-10,
    max_iterations: int = 5000,
) -> Record:
    """``steps`` backward-Euler steps of ``dt`` s from the drained start (the head in
    contact at the centre of the swing, the film full and at rest), each on the nodes of
    ``nodes`` at its end. ``max_iterations`` bounds a step's Newton updates: where the
    contact first moves off its start, the film's edge moves about a node an update (on
    3201 even nodes the second step takes about 1200). A Newton that finds no descent within
    10 times the tolerance has converged (:data:`solver.cavitation.sphere.STALL_FACTOR`); a
    step whose Newton stalls farther off is taken as two half steps, each of them halved
    again if it stalls, down to an eighth (:attr:`Record.retries` counts them)."""
    if steps < 1 or not dt > 0:
        msg = f'swinging march dt = {dt!r}, steps = {steps}: need dt > 0 and steps >= 1'
        raise ParameterError(msg)
    P = case.P
    k, Db = P.k_d, P.boundary_layer
    x = nodes(0.0)
    hg = case.gap(x)
    p = np.concatenate([[0.0], np.maximum((Db - hg[1:-1]) / k, 0.0), [0.0]])
    w = np.diff(control_bounds(x))
    state = _State(x, w, p, np.zeros_like(x), np.maximum(hg + k * p, Db))  # full, at rest
    sums = _Sums()
    fluid_steps = np.empty(steps)
    count = 0
    for step in range(1, steps + 1):
        state = _step(case, swing, nodes, state, step * dt, dt, sums, (tol, max_iterations), 3)
        fluid_steps[step - 1] = float(np.sum(state.w * state.p))
        count += len(state.x)
    span = steps * dt
    return Record(
        sums.fluid / span,
        sums.contact / span,
        sums.wear,
        count / steps,
        fluid_steps,
        sums.error,
        sums.remap_error,
        sums.retries,
    )
