"""What the solver carries from one step to the next (:class:`SolverState`, which checkpoints
save and restore) and what one step answers (:class:`StepResult`)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from solver.errors import ParameterError

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SolverState:
    """What the solver carries from one step to the next (all SI)."""

    steps: int
    """Converged time steps so far (each substep counts)."""
    eccentricity: Array
    """(3,) dimensionless eccentricity n of the last step."""
    eccentricity_rate: Array
    """(3,) dn/dt of the last step, 1/s (predicts the next trial eccentricity)."""
    pressure: Array
    """(nt, np) fluid pressure of the last step, Pa (warm start)."""
    pressure_rate: Array
    """(nt, np) dp/dt of the last step, Pa/s (predicts the next pressure)."""
    rho_h: Array
    """(nt, np) rho h of the last step, kg/m^2 (squeeze term)."""
    wear_depth: Array
    """(nt, np) accumulated linear wear u_w, m."""
    last_load: Array = field(default_factory=lambda: np.zeros(0))
    """(3,) the last sample's load, N, cup frame; empty before the first step and after a
    forward step. Substeps (``Parameters.substeps``) interpolate from it."""
    last_omega: Array = field(default_factory=lambda: np.zeros(0))
    """(3,) the last sample's angular velocity, rad/s; empty before the first step."""
    substeps_used: int = 0
    """Substeps of the last sample (the adaptive controller starts the next sample from
    half of it); 0 before the first."""
    wear_scale: float = 0.0
    """The largest wear volume increment of one sample so far, m^3: the floor under the
    relative wear error of the adaptive controller (``Parameters.substep_tol``)."""
    time_scheme: str = 'euler'
    """The ``Parameters.time_scheme`` the state was made with; a solver of the other
    scheme refuses it."""
    rho_h_before: Array = field(default_factory=lambda: np.zeros(0))
    """(nt, np) rho h of the step before the last, kg/m^2 (``bdf2``); empty without a
    history (then the next step is backward Euler)."""
    eccentricity_before: Array = field(default_factory=lambda: np.zeros(0))
    """(3,) n of the step before the last (``bdf2``); empty without a history."""
    last_dt: float = 0.0
    """Length of the last step, s (``bdf2``); 0 without a history."""
    wear_rate: Array = field(default_factory=lambda: np.zeros(0))
    """(nt, np) linear wear rate du_w/dt at the end of the last step, m/s (``bdf2``: the
    trapezoidal wear); empty without a history."""
    clock: float = 0.0
    """Time stepped so far, s (the clock of the memory)."""
    memory_t: Array = field(default_factory=lambda: np.zeros(0))
    """(m,) times of the entries of the cycle predictor's memory, s on :attr:`clock`
    (:mod:`solver.predictor`; empty with ``predictor = 'rate'``)."""
    memory_inputs: Array = field(default_factory=lambda: np.zeros((0, 12)))
    """(m, 12) their inputs (:func:`solver.predictor.key`)."""
    memory_pressure: NDArray[np.float32] = field(
        default_factory=lambda: np.zeros((0, 0, 0), np.float32)
    )
    """(m, nt, np) their converged fluid pressure, Pa, single precision."""
    memory_n: Array = field(default_factory=lambda: np.zeros((0, 3)))
    """(m, 3) their converged n."""
    rate_start: bool = False
    """The cycle predictor starts the next step's pressure from the rate extrapolation
    instead of from its match: at the last step that had a match, the extrapolation was
    the nearer of the two to the answer (:mod:`solver.predictor`)."""
    cavitation: str = 'reynolds'
    """The ``Parameters.cavitation`` the state was made with; a solver of the other
    condition refuses it. With ``'jfo'``, :attr:`rho_h` (and :attr:`rho_h_before`) hold the
    film content rho h (1 - r)."""
    cavity: Array = field(default_factory=lambda: np.zeros(0))
    """(nt, np) cavity fraction r of the last step (``'jfo'``); empty for ``'reynolds'``."""

    @property
    def has_history(self) -> bool:
        """Whether the next step can be a BDF2 step (two earlier levels are known)."""
        return self.last_dt > 0.0 and self.rho_h_before.size > 0

    def without_history(self) -> SolverState:
        """The same state with its time history dropped (the next step is backward
        Euler)."""
        zero = np.zeros(0)
        return replace(
            self,
            rho_h_before=zero,
            eccentricity_before=zero.copy(),
            last_dt=0.0,
            wear_rate=zero.copy(),
        )

    def to_arrays(self) -> dict[str, Array]:
        """Plain arrays, for checkpoints (``np.savez``) and messages."""
        return {
            'steps': np.array(self.steps),
            'eccentricity': self.eccentricity.copy(),
            'eccentricity_rate': self.eccentricity_rate.copy(),
            'pressure': self.pressure.copy(),
            'pressure_rate': self.pressure_rate.copy(),
            'rho_h': self.rho_h.copy(),
            'wear_depth': self.wear_depth.copy(),
            'last_load': self.last_load.copy(),
            'last_omega': self.last_omega.copy(),
            'substeps_used': np.array(self.substeps_used),
            'wear_scale': np.array(self.wear_scale),
            'time_scheme': np.array(self.time_scheme),
            'rho_h_before': self.rho_h_before.copy(),
            'eccentricity_before': self.eccentricity_before.copy(),
            'last_dt': np.array(self.last_dt),
            'wear_rate': self.wear_rate.copy(),
            'clock': np.array(self.clock),
            'memory_t': self.memory_t.copy(),
            'memory_inputs': self.memory_inputs.copy(),
            'memory_pressure': self.memory_pressure.copy(),
            'memory_n': self.memory_n.copy(),
            'rate_start': np.array(self.rate_start),
            'cavitation': np.array(self.cavitation),
            'cavity': self.cavity.copy(),
        }

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, ArrayLike]) -> SolverState:
        """Inverse of :meth:`to_arrays`.

        ``pressure_rate``, ``last_load`` and ``last_omega`` may be missing (a checkpoint of
        an earlier version): the first only speeds up the next step (zero rate); without the
        last two, substeps of the next step hold its own load and omega. The ``jacobian`` of
        earlier versions' checkpoints (the last factorised Jacobian, whose factorisation the
        next step reused) is ignored. A state without ``time_scheme`` is backward Euler's,
        one without ``cavitation`` the paper's condition's;
        one without the BDF2 history starts it with a backward-Euler step; one without the
        cycle predictor's memory starts it empty (and its next pressure from the match).
        """
        try:
            pressure = np.array(arrays['pressure'], dtype=float)
            rate = arrays.get('pressure_rate')
            return cls(
                steps=int(np.asarray(arrays['steps'])),
                eccentricity=np.array(arrays['eccentricity'], dtype=float),
                eccentricity_rate=np.array(arrays['eccentricity_rate'], dtype=float),
                pressure=pressure,
                pressure_rate=(
                    np.zeros_like(pressure) if rate is None else np.array(rate, dtype=float)
                ),
                rho_h=np.array(arrays['rho_h'], dtype=float),
                wear_depth=np.array(arrays['wear_depth'], dtype=float),
                last_load=_inputs(arrays, 'last_load'),
                last_omega=_inputs(arrays, 'last_omega'),
                substeps_used=int(np.asarray(arrays.get('substeps_used', 0))),
                wear_scale=float(np.asarray(arrays.get('wear_scale', 0.0))),
                time_scheme=str(np.asarray(arrays.get('time_scheme', 'euler'))),
                rho_h_before=np.array(arrays.get('rho_h_before', ()), dtype=float),
                eccentricity_before=np.array(
                    arrays.get('eccentricity_before', ()), dtype=float
                ).ravel(),
                last_dt=float(np.asarray(arrays.get('last_dt', 0.0))),
                wear_rate=np.array(arrays.get('wear_rate', ()), dtype=float),
                clock=float(np.asarray(arrays.get('clock', 0.0))),
                memory_t=np.array(arrays.get('memory_t', ()), dtype=float).ravel(),
                memory_inputs=np.array(
                    arrays.get('memory_inputs', np.zeros((0, 12))), dtype=float
                ).reshape(-1, 12),
                memory_pressure=np.array(
                    arrays.get('memory_pressure', np.zeros((0, 0, 0))), dtype=np.float32
                ),
                memory_n=np.array(arrays.get('memory_n', np.zeros((0, 3))), dtype=float).reshape(
                    -1, 3
                ),
                rate_start=bool(np.asarray(arrays.get('rate_start', False))),
                cavitation=str(np.asarray(arrays.get('cavitation', 'reynolds'))),
                cavity=np.array(arrays.get('cavity', ()), dtype=float),
            )
        except KeyError as exc:
            msg = f'solver state is missing the array {exc.args[0]!r}'
            raise ParameterError(msg) from None


@dataclass(frozen=True)
class StepResult:
    """Answer of one time step (SI units; fields on the grid are (n_theta, n_phi))."""

    eccentricity: Array
    """(3,) dimensionless eccentricity n, cup frame."""
    load: Array
    """(3,) load integrated from p_t, eq. (26), N, cup frame."""
    load_reference: Array | None
    """(3,) prescribed load (inverse problem), N; None for the forward problem."""
    pressure: Array
    """Fluid pressure p, Pa."""
    contact_pressure: Array
    """Contact pressure p_c, Pa."""
    film: Array
    """Film thickness h, m."""
    wear_depth: Array
    """Accumulated linear wear u_w after this step, m."""
    wear_volume: float
    """Accumulated wear volume, eq. (26), m^3."""
    wear_volume_increment: float
    """Wear volume of this step, m^3."""
    converged: bool
    iterations: int
    """Newton updates (the reference algorithm counts its pressure iterations)."""
    linear_solves: int
    """Solves with the Reynolds Jacobian."""
    factorizations: int
    """Sparse LU factorisations of the Reynolds Jacobian (a solve may reuse one)."""
    pressure_residuals: tuple[float, ...]
    load_residuals: tuple[float, ...]
    substeps: int = 1
    """Backward-Euler steps this sample was solved in (the accepted answer's)."""
    substep_error: float = 0.0
    """The adaptive controller's error estimate of the accepted answer over
    ``Parameters.substep_tol`` (<= 1: within it); 0 without the controller."""
    retries: int = 0
    """Times the sample was solved again in more substeps after it did not converge
    (:data:`RETRY_FACTORS`); 0 when the first attempt converged."""
    cavity: Array = field(default_factory=lambda: np.zeros(0))
    """Cavity fraction r of the mass-conserving condition (``cavitation = 'jfo'``), 0 in a
    full film; empty under the paper's (38)."""

    @property
    def total_pressure(self) -> Array:
        """p_t = p + p_c, Pa."""
        return self.pressure + self.contact_pressure

    @property
    def p_max(self) -> float:
        """Peak total pressure, Pa."""
        return float(np.max(self.total_pressure))

    @property
    def h_min(self) -> float:
        """Minimum film thickness, m."""
        return float(np.min(self.film))

    @property
    def full_film(self) -> bool:
        """True when no node is in contact (full-film regime), False when mixed."""
        return not bool(np.any(self.contact_pressure > 0.0))

    @property
    def film_fraction(self) -> Array:
        """The share of the gap the fluid fills, ``1 - r`` (-), under the mass-conserving
        condition; empty under the paper's (38), which has no such field."""
        return 1.0 - self.cavity


def _inputs(arrays: Mapping[str, ArrayLike], name: str) -> Array:
    """A state's last input vector: (3,) or empty."""
    v = np.array(arrays.get(name, ()), dtype=float).ravel()
    if v.size not in (0, 3):
        msg = f'solver state {name!r} has {v.size} values, not 3 (or none)'
        raise ParameterError(msg)
    return v
