"""Synovial fluid: Dowson-Higginson density (5) and Barus x Cross viscosity (6)-(7).

All functions take and return arrays of any common shape; pressures in Pa, shear rates in
1/s, densities in kg/m^3, viscosities in Pa s.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from solver.parameters import Parameters

Array = NDArray[np.float64]


def density(P: Parameters, p: Array) -> tuple[Array, Array]:
    """Density ``rho(p)`` of eq. (5) and ``d rho / d p`` of eq. (34)."""
    a, b = P.a_rho, P.b_rho
    rho = P.rho_0 * (a + b * p) / (a + p)
    drho = P.rho_0 * a * (b - 1.0) / (a + p) ** 2
    return rho, drho


def effective_viscosity(P: Parameters, gamma: Array) -> tuple[Array, Array]:
    """Cross viscosity ``mu_eff(gamma)`` of eq. (7) and its derivative of eq. (33).

    The derivative behaves like ``gamma**(n-1)`` and is unbounded at ``gamma = 0`` for
    ``n < 1``; there the function is not differentiable and 0 is returned (a one-sided
    choice that keeps Newton's matrix finite; the residual itself is exact).
    """
    k, n = P.cross_k, P.cross_n
    g = np.maximum(gamma, 0.0)
    kg = k * g**n
    mu_eff = P.mu_inf + (P.mu_0 - P.mu_inf) / (1.0 + kg)
    positive = g > 0.0
    safe = np.where(positive, g, 1.0)
    dmu = np.where(
        positive, -k * n * safe ** (n - 1.0) * (P.mu_0 - P.mu_inf) / (1.0 + kg) ** 2, 0.0
    )
    return mu_eff, dmu


def viscosity(P: Parameters, gamma: Array, p: Array) -> tuple[Array, Array, Array]:
    """Viscosity ``mu = mu_eff(gamma) exp(alpha_mu p)`` of eq. (6).

    Returns
    -------
    mu, dmu_dgamma, dmu_dp : arrays
        The viscosity and its partial derivatives at fixed ``p`` and fixed ``gamma``.
    """
    mu_eff, dmu_eff = effective_viscosity(P, gamma)
    barus = np.exp(P.alpha_mu * p)
    mu = mu_eff * barus
    return mu, dmu_eff * barus, P.alpha_mu * mu
