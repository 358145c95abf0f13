"""Model parameters: the paper's Table 1 in SI units, validated on construction."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

from solver.errors import ParameterError

ALGORITHMS = ('coupled', 'reference')
"""``coupled``: one Newton on pressure and eccentricity (load rows bordered onto the Reynolds
Jacobian). ``reference``: the paper's nested Newton of section 2.4, eqs. (38)-(43)."""

STARTS = ('separated', 'dry')
"""``separated``: the head starts centred and the squeeze film carries the first load (the
paper's run). ``dry``: the first trial eccentricity is the dry-contact position."""


@dataclass(frozen=True, kw_only=True)
class Parameters:
    """Parameters of the MEHL hip model. Defaults are the paper's Table 1, SI units.

    Every field is validated: NaN, a non-positive length, a grid below 5 nodes, a Poisson
    ratio outside (-1, 0.5) or an unknown algorithm raise :class:`ParameterError` naming
    the field and the value.
    """

    n_theta: int = 100
    """Grid nodes in theta, rim included (-)."""
    n_phi: int = 100
    """Grid nodes in phi, rim included (-)."""
    head_radius: float = 14e-3
    """Femoral head radius r (m)."""
    clearance: float = 100e-6
    """Radial clearance c = R - r (m)."""
    cup_thickness: float = 9.5e-3
    """Cup thickness H (m)."""
    young_modulus: float = 1e9
    """Cup Young modulus E (Pa)."""
    poisson_ratio: float = 0.4
    """Cup Poisson ratio nu (-)."""
    mu_0: float = 40.0
    """Cross viscosity at zero shear rate (Pa s)."""
    mu_inf: float = 9e-3
    """Cross viscosity at infinite shear rate (Pa s)."""
    cross_k: float = 9.54
    """Cross model constant k (s^n)."""
    cross_n: float = 0.73
    """Cross model exponent n (-)."""
    alpha_mu: float = 19.8e-9
    """Barus pressure-viscosity coefficient (1/Pa)."""
    rho_0: float = 850.0
    """Nominal density (kg/m^3)."""
    a_rho: float = 5.9e8
    """Dowson-Higginson a (Pa)."""
    b_rho: float = 1.34
    """Dowson-Higginson b (-)."""
    p_0: float = 0.0
    """Rim (boundary) pressure (Pa)."""
    boundary_layer: float = 30e-9
    """Boundary layer thickness Delta_b (m)."""
    roughness: float = 0.1e-6
    """Combined average roughness R_a (m)."""
    wear_factor: float = 1e-16
    """Nominal wear factor k_w0 (m^2/N = m^3/(N m)); 1e-7 mm^3/(N m)."""
    alpha_w: float = 2.24
    """Modified Archard exponent (-)."""
    inclination: float = math.radians(45.0)
    """Cup inclination alpha_in (rad)."""
    anteversion: float = math.radians(90.0)
    """Cup anteversion beta_av (rad)."""
    tol_p: float = 1e-5
    """Pressure tolerance of eq. (38) (-)."""
    tol_N: float = 1e-2
    """Load tolerance of eq. (43) (-)."""
    u_r: float = 0.2
    """Relaxation parameter u_r of eq. (39) (-)."""
    tau_r: float = 0.2
    """Relaxation parameter tau_r of eq. (39) (-)."""
    eps_jacobian: float = 1e-4
    """Relative increment of the finite-difference load Jacobian, eq. (42) (-)."""
    max_pressure_iterations: int = 200
    """Newton iterations allowed for one pressure solve (-)."""
    max_load_iterations: int = 50
    """Eccentricity (outer) iterations allowed per step (-)."""
    substeps: int = 1
    """Backward-Euler steps per sample (-): :meth:`solver.Solver.step` splits its ``dt`` into
    this many equal steps, with the load (or eccentricity) and omega interpolated linearly
    from the previous sample's. The wear converges slowly in the time step (README, "Wear
    and the time step"); 1 is one step per sample, as in the paper."""
    algorithm: str = 'coupled'
    """``'coupled'`` or ``'reference'`` (the paper's nested Newton)."""
    start: str = 'separated'
    """Initial state: ``'separated'`` (paper) or ``'dry'`` (dry-contact position)."""

    def __post_init__(self) -> None:
        for field in fields(self):
            value = getattr(self, field.name)
            if field.type in ('int', int):
                _check_int(field.name, value)
            elif field.type in ('float', float):
                _check_float(field.name, value)
        for name in ('n_theta', 'n_phi'):
            if getattr(self, name) < 5:
                _fail(name, getattr(self, name), 'needs at least 5 nodes')
        positive = (
            'head_radius',
            'clearance',
            'cup_thickness',
            'young_modulus',
            'mu_0',
            'mu_inf',
            'cross_k',
            'cross_n',
            'rho_0',
            'a_rho',
            'b_rho',
            'boundary_layer',
            'roughness',
            'tol_p',
            'tol_N',
            'u_r',
            'tau_r',
            'eps_jacobian',
            'max_pressure_iterations',
            'max_load_iterations',
            'substeps',
        )
        for name in positive:
            if getattr(self, name) <= 0:
                _fail(name, getattr(self, name), 'must be positive')
        for name in ('alpha_mu', 'wear_factor', 'alpha_w', 'p_0'):
            if getattr(self, name) < 0:
                _fail(name, getattr(self, name), 'must not be negative')
        if not -1.0 < self.poisson_ratio < 0.5:
            _fail('poisson_ratio', self.poisson_ratio, 'must lie in (-1, 0.5)')
        if self.boundary_layer >= self.clearance:
            _fail('boundary_layer', self.boundary_layer, 'must be smaller than clearance')
        if self.u_r > 1:
            _fail('u_r', self.u_r, 'must lie in (0, 1]')
        if self.algorithm not in ALGORITHMS:
            _fail('algorithm', self.algorithm, f'must be one of {ALGORITHMS}')
        if self.start not in STARTS:
            _fail('start', self.start, f'must be one of {STARTS}')

    @property
    def cup_radius(self) -> float:
        """Cup radius R = r + c (m)."""
        return self.head_radius + self.clearance

    @property
    def k_d(self) -> float:
        """Constrained-column compliance k_d of eq. (19) (m/Pa)."""
        R, H, E, nu = self.cup_radius, self.cup_thickness, self.young_modulus, self.poisson_ratio
        g = (1.0 + H / R) ** 3
        return R * (g - 1.0) / (E * (1.0 / (1.0 - 2.0 * nu) + 2.0 / (1.0 + nu) * g))

    @property
    def pressure_cap(self) -> float:
        """Upper bound on Newton iterates of the fluid pressure (Pa): ten times the pressure
        that would deform the cup by a whole clearance, ``10 c / k_d``. A safeguard against
        overflow of the Barus exponential; converged solutions lie far below it."""
        return 10.0 * self.clearance / self.k_d

    def replace(self, **changes: Any) -> Parameters:
        """Return a copy with ``changes`` applied (validated)."""
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        unknown = set(changes) - set(values)
        if unknown:
            msg = f'unknown parameter(s): {sorted(unknown)}'
            raise ParameterError(msg)
        values.update(changes)
        return Parameters(**values)

    def to_dict(self) -> dict[str, Any]:
        """Plain ``{field: value}`` dictionary (for metadata and ROS parameters)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


def _fail(name: str, value: object, why: str) -> None:
    msg = f'Parameters.{name} = {value!r}: {why}'
    raise ParameterError(msg)


def _check_int(name: str, value: object) -> None:
    if isinstance(value, bool) or not isinstance(value, int):
        _fail(name, value, 'must be an integer')


def _check_float(name: str, value: object) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(name, value, 'must be a number')
    if not math.isfinite(float(value)):  # type: ignore[arg-type]
        _fail(name, value, 'must be finite')
