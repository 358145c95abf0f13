"""The time-stepping MEHL solver: one call of :meth:`Solver.step` per gait sample."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from solver import predictor
from solver.cavitation.condition import Condition, condition_for
from solver.closed_form import dry_position
from solver.errors import ConvergenceError, ParameterError
from solver.film import geometric_gap
from solver.fluid import density
from solver.grid import Grid, graded_nodes, make_grid
from solver.linear import factorize
from solver.newton import StepProblem
from solver.parameters import Parameters
from solver.reynolds import jacobian_data, residual_d_dn, volume
from solver.reynolds import load as load_integral
from solver.state import SolverState, StepResult
from solver.time_schemes import TimeScheme, scheme_for
from solver.wear import wear_rate

Array = NDArray[np.float64]

RETRY_FACTORS = (2, 4)
"""A sample that does not converge is solved again in 2 and then 4 times its substeps."""


class Solver:
    """MEHL solver of the paper, stepping in time and carrying its state.

    Examples
    --------
    >>> s = Solver(Parameters(n_theta=21, n_phi=21))
    >>> r = s.step(load=[0.0, 1000.0, 0.0], omega=[0.0, 0.0, 1.0], dt=0.01)
    """

    def __init__(self, parameters: Parameters | None = None) -> None:
        self.parameters = parameters or Parameters()
        self.condition: Condition = condition_for(self.parameters)
        """The cavitation condition, chosen once (:mod:`solver.cavitation.condition`)."""
        self.scheme: TimeScheme = scheme_for(self.parameters)
        """The time scheme, chosen once (:mod:`solver.time_schemes`)."""
        self.grid: Grid = grid_for(self.parameters)
        self._state = self.initial_state()
        self._ring = predictor.Ring()
        """The buffers the cycle predictor's memory grows in."""
        self._compile()

    def _compile(self) -> None:
        """Compile the model's node loops now (or load them from numba's cache), so that
        the first sample of a live run does not wait seconds for it."""
        s, g = self._state, self.grid
        prob = StepProblem(
            self.parameters, g, s.wear_depth, s.rho_h, s.eccentricity, np.zeros(3), 1.0
        )
        st = prob.evaluate(s.pressure, s.eccentricity)
        R = prob.residual(s.pressure, st)
        factorize(g, jacobian_data(g, prob.R, prob.dt, st, s.pressure)).solve(R)
        residual_d_dn(g, prob.R, prob.dt, st, s.pressure)

    def initial_state(self, load: ArrayLike | None = None) -> SolverState:
        """State before the first step: ``start='separated'`` (centred head) or ``'dry'``.

        The dry start places the head at the dry-contact position of ``load`` (N, cup
        frame; along the cup axis when omitted).
        """
        P, g = self.parameters, self.grid
        n = np.zeros(3)
        if P.start == 'dry':
            n = dry_position(P, np.array([0.0, 1.0, 0.0] if load is None else load, dtype=float))
        p = np.full(g.shape, P.p_0)
        h = np.maximum(geometric_gap(P, g, n) + P.k_d * p, P.boundary_layer)
        rho_h = density(P, p)[0] * h
        zero = np.zeros(g.shape)
        return SolverState(
            0,
            n,
            np.zeros(3),
            p,
            zero,
            rho_h,
            zero.copy(),
            time_scheme=P.time_scheme,
            cavitation=P.cavitation,
            cavity=self.condition.empty_cavity(g.shape),
        )

    @property
    def state(self) -> SolverState:
        """A copy of the current state."""
        return SolverState.from_arrays(self._state.to_arrays())

    def state_since(self, t: float) -> SolverState:
        """The current state with the cycle predictor's memory cut to its entries newer
        than ``t`` s (:func:`solver.predictor.since`), the rest not copied: what a solver in
        another process sends back with each answer (:attr:`state` copies the whole memory,
        0.3 ms a step at 41 x 41). Its arrays are the solver's own: send or copy it before
        the next step."""
        return predictor.since(self._state, t)

    @property
    def memory_entries(self) -> int:
        """The entries of the cycle predictor's memory in the current state."""
        return int(self._state.memory_t.size)

    def restore(self, state: SolverState) -> None:
        """Continue from ``state`` (e.g. a checkpoint)."""
        shape = self.grid.shape
        if state.time_scheme != self.parameters.time_scheme:
            msg = (
                f'the state was made with time_scheme {state.time_scheme!r}, this solver '
                f'steps with {self.parameters.time_scheme!r}'
            )
            raise ParameterError(msg)
        if state.cavitation != self.parameters.cavitation:
            msg = (
                f'the state was made with cavitation {state.cavitation!r}, this solver '
                f'uses {self.parameters.cavitation!r}'
            )
            raise ParameterError(msg)
        for name in ('pressure', 'pressure_rate', 'rho_h', 'wear_depth'):
            if getattr(state, name).shape != shape:
                msg = f'state.{name} has shape {getattr(state, name).shape}, grid is {shape}'
                raise ParameterError(msg)
        for name in ('rho_h_before', 'wear_rate', 'cavity'):
            if getattr(state, name).size and getattr(state, name).shape != shape:
                msg = f'state.{name} has shape {getattr(state, name).shape}, grid is {shape}'
                raise ParameterError(msg)
        self._state = SolverState.from_arrays(state.to_arrays())

    def step(
        self,
        *,
        omega: ArrayLike,
        dt: float,
        load: ArrayLike | None = None,
        eccentricity: ArrayLike | None = None,
        after_gap: bool = False,
    ) -> StepResult:
        """Solve one time step (one sample).

        With ``Parameters.substeps`` = k > 1 the interval is solved as k backward-Euler
        steps of ``dt / k``, the inputs interpolated linearly from the previous sample's
        (held at this sample's before the first, and with ``after_gap``); the result is the
        last one's, with the iterations, solves, factorisations and residual histories of
        all k and the wear increment of the whole interval.

        Parameters
        ----------
        omega : (3,) array
            Angular velocity of the head, cup frame, rad/s.
        dt : float
            Time since the previous sample, s (> 0).
        load : (3,) array, optional
            Inverse problem: the load on the cup, cup frame, N.
        eccentricity : (3,) array, optional
            Forward problem: the dimensionless eccentricity n.
        after_gap : bool
            The previous sample is not this one's predecessor (a dropout of the input
            stream): substeps hold this sample's load and omega instead of interpolating
            from the previous sample's.

        Raises
        ------
        ParameterError
            Bad input (wrong shape, non-finite values, dt <= 0, both or neither of load
            and eccentricity).
        ConvergenceError
            The step did not converge, nor did its retries in 2 and 4 times the substeps
            (:data:`RETRY_FACTORS`); the state is exactly as before the call.
        """
        w = _vector('omega', omega)
        if not (isinstance(dt, (int, float)) and np.isfinite(dt) and dt > 0):
            msg = f'dt = {dt!r}: must be a positive finite number of seconds'
            raise ParameterError(msg)
        if (load is None) == (eccentricity is None):
            msg = 'give exactly one of load= (inverse problem) and eccentricity= (forward)'
            raise ParameterError(msg)
        N = None if load is None else _vector('load', load)
        n = None if eccentricity is None else _vector('eccentricity', eccentricity)
        P, s0 = self.parameters, self._state
        # inputs linear in time from the last sample's (held where there is none)
        w0 = s0.last_omega if (s0.last_omega.size and not after_gap) else w
        N0 = s0.last_load if (N is not None and s0.last_load.size and not after_gap) else N
        inputs = (w0, w, N0, N, s0.eccentricity, n)
        # after a dropout the levels before it are not this sample's history
        start = s0.without_history() if after_gap else s0
        self._state = start
        try:
            if P.substep_tol > 0.0:
                return self._adaptive(inputs, float(dt))
            if P.substeps == 1:
                return self._advance(w, float(dt), N, n)
            return self._interval(P.substeps, inputs, float(dt))
        except ConvergenceError as exc:
            failure = exc
        # the retry ladder: the same interval in more, shorter steps (each from the state
        # before the sample; the coupled algorithm has already tried its nested fallback)
        for retry, factor in enumerate(RETRY_FACTORS, start=1):
            self._state = start
            try:
                r = self._interval(factor * P.substeps, inputs, float(dt))
            except ConvergenceError as exc:
                failure = exc
                continue
            return replace(r, retries=retry)
        self._state = s0
        k = [f * P.substeps for f in RETRY_FACTORS]
        msg = f'{failure}; retried in {" and ".join(map(str, k))} substeps, neither converged'
        raise ConvergenceError(msg) from failure

    def _interval(self, k: int, inputs: tuple[Any, ...], dt: float) -> StepResult:
        """The sample interval ``dt`` in ``k`` backward-Euler steps, the inputs
        ``(w0, w, N0, N, n0, n)`` interpolated linearly; a failed substep leaves the state
        as before the interval."""
        w0, w, N0, N, n0, n = inputs
        s0 = self._state
        results: list[StepResult] = []
        try:
            for i in range(1, k + 1):
                a = i / k
                last = i == k
                results.append(
                    self._advance(
                        w if last else w0 + a * (w - w0),
                        dt / k,
                        None if N is None or N0 is None else (N if last else N0 + a * (N - N0)),
                        None if n is None else (n if last else n0 + a * (n - n0)),
                    )
                )
        except Exception:  # a failed substep: the state as before the sample
            self._state = s0
            raise
        r = results[-1]
        self._state = replace(self._state, substeps_used=k)
        return replace(
            r,
            wear_volume_increment=r.wear_volume
            - volume(self.grid, self.parameters.cup_radius, s0.wear_depth),
            iterations=sum(x.iterations for x in results),
            linear_solves=sum(x.linear_solves for x in results),
            factorizations=sum(x.factorizations for x in results),
            pressure_residuals=tuple(v for x in results for v in x.pressure_residuals),
            load_residuals=tuple(v for x in results for v in x.load_residuals),
            substeps=k,
        )

    def _adaptive(self, inputs: tuple[Any, ...], dt: float) -> StepResult:
        """Step doubling: the interval in k and in 2k substeps from the same state, k
        doubling until the two agree to ``substep_tol`` (relative, on n and on the wear
        increment) or 2k reaches ``max_substeps``; the 2k answer is kept. The first 2k is
        half the last sample's count (k at least ``substeps``), so that a calm interval
        steps back down."""
        P, s0 = self.parameters, self._state
        k = max(P.substeps, s0.substeps_used // 4)
        coarse = self._interval(k, inputs, dt)
        cost = [coarse]
        while True:
            self._state = s0
            fine = self._interval(2 * k, inputs, dt)
            cost.append(fine)
            e = _doubling_error(coarse, fine, s0.wear_scale) / P.substep_tol
            if e <= 1.0 or 4 * k > P.max_substeps:
                break
            coarse, k = fine, 2 * k
        dV = abs(fine.wear_volume_increment)
        self._state = replace(self._state, wear_scale=max(s0.wear_scale, dV))
        return replace(
            fine,
            iterations=sum(x.iterations for x in cost),
            linear_solves=sum(x.linear_solves for x in cost),
            factorizations=sum(x.factorizations for x in cost),
            substep_error=e,
        )

    def _start(self, s: SolverState, N_ref: Array, w: Array, dt: float) -> predictor.Start:
        """The start of a step of ``dt`` s from ``s`` to the load ``N_ref`` (N) with the
        angular velocity ``w``: the pressure (Pa) and the trial eccentricities, extrapolated
        from the last step's rates, or from the gait's last cycle where the cycle
        predictor's memory matches (the eccentricity always, the pressure unless the
        extrapolation was the nearer at the last match, :attr:`SolverState.rate_start`).

        The pressure is the condition's field (:meth:`Condition.field`: p, or under the
        mass-conserving condition p and r in one signed field)."""
        P, g, c = self.parameters, self.grid, self.condition
        r = self._cavity(s)
        extrapolated = c.rate_start(P, s, r, dt)
        trials = predictor.rate_trials(s, dt)
        if P.predictor != 'cycle':
            return predictor.Start(extrapolated, trials, None, None, extrapolated, None)
        memory, k, found = predictor.lookup(s, g.shape, N_ref, w, dt, c.field(s.pressure, r))
        if found is None or predictor.still(w):
            return predictor.Start(extrapolated, trials, memory, k, extrapolated, None)
        matched = np.clip(found[0], c.field_floor(), P.pressure_cap)
        pressure = extrapolated if s.rate_start else matched
        return predictor.Start(pressure, (found[1], *trials), memory, k, extrapolated, matched)

    def _cavity(self, s: SolverState) -> Array:
        """The cavity fraction of ``s`` on this grid (none: zeros)."""
        return s.cavity if s.cavity.shape == self.grid.shape else np.zeros(self.grid.shape)

    def _advance(
        self, w: Array, dt: float, N_ref: Array | None, n_target: Array | None
    ) -> StepResult:
        """One time step of ``dt`` s to the load ``N_ref`` (inverse problem) or the
        eccentricity ``n_target`` (forward), with the angular velocity ``w``: backward
        Euler, or BDF2 (``Parameters.time_scheme``) where the state has a history."""
        P, g, s = self.parameters, self.grid, self._state
        if P.start == 'dry' and s.steps == 0 and N_ref is not None:
            s = self.initial_state(N_ref)
        # d/dt y = a0 (y - y_old) / dt: a step of either scheme in backward-Euler form
        lv = self.scheme.levels(s, dt)
        weight: Array | None = None
        rho_h_old = lv.rho_h
        if lv.second_order:
            weight, rho_h_old = self.condition.bdf2_old(lv.a0, s.rho_h, lv.rho_h)
        prob = StepProblem(P, g, s.wear_depth, rho_h_old, lv.n, w, dt / lv.a0)
        sol, cavity, start = self.condition.step(
            P, prob, s, self._cavity(s), w, dt, N_ref, n_target, self._start, weight
        )
        st = sol.state
        rate = wear_rate(P, st.h, st.p_t, st.v_sl)
        u_w = self.scheme.wear_depth(s, rate, dt, lv)
        R = P.cup_radius
        V_before = volume(g, R, s.wear_depth)
        V = volume(g, R, u_w)
        later: dict[str, Any] = {'rate_start': s.rate_start}
        moving = not predictor.still(w)
        if start is not None and start.memory is not None and not moving:
            later.update(predictor.fields(start.memory))  # a rest: the memory as it was
        elif start is not None and start.memory is not None and start.key is not None:
            # what the predictor starts from: p, or, mass-conserving, p and r in one field
            answer = self.condition.field(sol.p, cavity)
            m = predictor.remember(start.memory, s.clock + dt, start.key, answer, sol.n, self._ring)
            later.update(predictor.fields(m))
            if start.matched is not None:
                later['rate_start'] = predictor.rate_nearer(start, answer)
        later.update(self.scheme.history(s, rate, dt))
        self._state = SolverState(
            steps=s.steps + 1,
            eccentricity=sol.n.copy(),
            eccentricity_rate=(sol.n - s.eccentricity) / dt,
            pressure=sol.p,
            pressure_rate=(sol.p - s.pressure) / dt,
            # the film content: rho h (1 - r) with the mass-conserving condition
            rho_h=self.condition.content(st, cavity),
            wear_depth=u_w,
            last_load=np.zeros(0) if N_ref is None else N_ref.copy(),
            last_omega=w.copy(),
            time_scheme=P.time_scheme,
            clock=s.clock + dt if moving else s.clock,
            cavitation=P.cavitation,
            cavity=cavity,
            **later,
        )
        h = sol.history
        return StepResult(
            eccentricity=sol.n.copy(),
            load=load_integral(g, R, st.p_t),
            load_reference=N_ref,
            pressure=sol.p.copy(),
            contact_pressure=st.p_c.copy(),
            film=st.h.copy(),
            wear_depth=u_w.copy(),
            wear_volume=V,
            wear_volume_increment=V - V_before,
            converged=True,
            iterations=len(h.pressure),
            linear_solves=h.pressure_solves,
            factorizations=h.factorizations,
            pressure_residuals=tuple(h.pressure),
            load_residuals=tuple(h.load),
            cavity=cavity.copy(),
        )


def grid_for(P: Parameters) -> Grid:
    """The grid of ``P``: uniform, or graded into the loaded band (``P.grid_grading``)."""
    if P.grid_grading == 1.0:
        return make_grid(P.n_theta, P.n_phi)
    theta = graded_nodes(P.n_theta, P.grid_grading, P.band_theta_lo, P.band_theta_hi)
    phi = graded_nodes(P.n_phi, P.grid_grading, P.band_phi_lo, P.band_phi_hi)
    return make_grid(P.n_theta, P.n_phi, theta, phi)


def _doubling_error(coarse: StepResult, fine: StepResult, wear_scale: float) -> float:
    """The step-doubling estimate: the larger of the relative change of n and of the wear
    increment (the latter over a floor of 1 % of the largest increment so far, so that the
    swing phase, with hardly any wear, does not drive the step)."""
    n = float(
        np.linalg.norm(fine.eccentricity - coarse.eccentricity)
        / max(float(np.linalg.norm(fine.eccentricity)), 1e-12)
    )
    dV_f, dV_c = fine.wear_volume_increment, coarse.wear_volume_increment
    floor = max(0.01 * wear_scale, 1e-300)
    return max(n, abs(dV_f - dV_c) / max(abs(dV_f), floor))


def _vector(name: str, value: ArrayLike | None) -> Array:
    v = np.asarray(value, dtype=float)
    if v.shape != (3,):
        msg = f'{name} must have 3 components, got shape {v.shape}'
        raise ParameterError(msg)
    if not np.all(np.isfinite(v)):
        msg = f'{name} = {v.tolist()}: components must be finite'
        raise ParameterError(msg)
    return v
