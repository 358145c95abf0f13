"""Shared inputs of the solver tests."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from solver import Parameters, hip_to_cup
from solver.gait import make_cycle


def gait_inputs(
    P: Parameters, samples: int = 70
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """subject01's cycle in the cup frame: loads (k, 3) N, omega (k, 3) rad/s, dt s."""
    c = make_cycle('opensim-subject01', samples_per_cycle=samples)
    N = hip_to_cup(c.load, P.inclination, P.anteversion)
    W = hip_to_cup(c.omega, P.inclination, P.anteversion)
    return N, W, c.period / samples
