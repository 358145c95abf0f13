"""Density (5) and viscosity (6)-(7) with their derivatives (33)-(34)."""

from __future__ import annotations

import numpy as np

from solver import Parameters
from solver.fluid import density, effective_viscosity, viscosity

P = Parameters()


def test_density_limits_and_derivative() -> None:
    p = np.array([0.0, 1e6, 1e8, 1e12])
    rho, drho = density(P, p)
    assert rho[0] == P.rho_0
    assert rho[-1] == np.float64(rho[-1]) and abs(rho[-1] / P.rho_0 - P.b_rho) < 1e-3
    assert np.all(np.diff(rho) > 0)
    h = 1e-3 * (p + 1.0)
    assert np.allclose((density(P, p + h)[0] - density(P, p - h)[0]) / (2 * h), drho, rtol=1e-5)


def test_cross_viscosity_limits_and_derivative() -> None:
    gamma = np.array([0.0, 1e-3, 1.0, 1e3, 1e9])
    mu, dmu = effective_viscosity(P, gamma)
    assert mu[0] == P.mu_0
    assert abs(mu[-1] - P.mu_inf) / P.mu_inf < 1e-3
    assert np.all(np.diff(mu) < 0)
    g = gamma[1:4]
    h = 1e-6 * g
    fd = (effective_viscosity(P, g + h)[0] - effective_viscosity(P, g - h)[0]) / (2 * h)
    assert np.allclose(fd, dmu[1:4], rtol=1e-5)
    assert dmu[0] == 0.0  # not differentiable at zero shear: the one-sided choice


def test_barus_factor() -> None:
    mu, _dmu_dg, dmu_dp = viscosity(P, np.array([10.0]), np.array([1e7]))
    mu_eff = effective_viscosity(P, np.array([10.0]))[0]
    assert np.allclose(mu, mu_eff * np.exp(P.alpha_mu * 1e7))
    assert np.allclose(dmu_dp, P.alpha_mu * mu)
