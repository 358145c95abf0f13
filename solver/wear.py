"""Modified Archard wear, eqs. (13)-(14), (40), and the annual rate (44)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from solver.parameters import Parameters

Array = NDArray[np.float64]

CYCLES_PER_YEAR = 1.0e6
"""Gait cycles of an average person in one year (paper, section 3)."""


def wear_rate(P: Parameters, h: Array, p_t: Array, v_sl: Array) -> Array:
    """Linear wear rate ``tau_w = k_w0 (h/R_a)^-alpha_w p_t v_sl`` of eq. (13), m/s."""
    k_w = P.wear_factor * (h / P.roughness) ** (-P.alpha_w)
    return k_w * p_t * v_sl


def annual_wear_rate(cycle_volume: float) -> float:
    """Volumetric wear rate of eq. (44) in mm^3/year from the wear of one cycle in m^3."""
    return cycle_volume * CYCLES_PER_YEAR * 1e9
