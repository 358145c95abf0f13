"""A gait cycle as the solver takes it (:class:`GaitCycle`), where the bundled gait data
lives, and the angles of OpenSim's normalised cycle (the motion of a file that has loads
only)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from solver.gait.signals import PeriodicSignal
from solver.gait.storage import read_storage

Array = NDArray[np.float64]

BUNDLED_DATA_DIR = Path(__file__).resolve().parent / 'data' / 'opensim'
"""The OpenSim files shipped with the package (CC BY 3.0, ``PROVENANCE.md`` beside them)."""


def default_data_dir() -> Path:
    """``$HIP_MEHL_DATA`` when set, else the OpenSim files shipped in the package
    (:data:`BUNDLED_DATA_DIR`)."""
    import os

    env = os.environ.get('HIP_MEHL_DATA')
    if env:
        return Path(env)
    return BUNDLED_DATA_DIR


@dataclass(frozen=True)
class GaitCycle:
    """Hip load and motion sampled for the solver, hip frame, SI units."""

    time: Array
    """(k,) sample times from the first heel strike, s."""
    load: Array
    """(k, 3) force of the head on the cup, N."""
    omega: Array
    """(k, 3) angular velocity of the femur relative to the pelvis, rad/s."""
    angles: Array
    """(k, 3) flexion, adduction, rotation, rad."""
    period: float
    """Cycle period, s."""
    side: str
    source: str
    description: str
    licence: str
    extra: dict[str, str] = field(default_factory=dict)

    def samples(self, part: slice) -> GaitCycle:
        """The same cycle cut to the samples ``part`` (e.g. ``slice(12)``: the first 12)."""
        return replace(
            self,
            time=self.time[part],
            load=self.load[part],
            omega=self.omega[part],
            angles=self.angles[part],
        )

    def metadata(self) -> dict[str, str]:
        """Provenance as strings (for bag metadata)."""
        return {
            'source': self.source,
            'description': self.description,
            'licence': self.licence,
            'side': self.side,
            'period_s': repr(self.period),
            'samples': str(self.time.size),
            **self.extra,
        }


def normal_angles(data: Path, side: str) -> PeriodicSignal:
    """Angles of the normalised cycle ``normal_gait_cycle.mot`` (t = 0..1)."""
    tab = read_storage(data / 'normal_gait_cycle.mot')
    s = 'r' if side == 'right' else 'l'
    deg = np.pi / 180.0 if tab.in_degrees else 1.0
    A = np.stack([tab.column(f'hip_{q}_{s}') for q in ('flexion', 'adduction', 'rotation')], 1)
    return PeriodicSignal.fit(tab.column('time'), A * deg, period=1.0, harmonics=12)
