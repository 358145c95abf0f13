"""The EHL study of eq. (45): n_y ramped 0 -> 1.1 over 0.1 s, omega_z = 500 rad/s, for
radial clearances of 80-140 um (the paper's Figs. 21-22). Values found are in docs/physics.md."""

from __future__ import annotations

import numpy as np
import pytest

from solver import Parameters, Solver, StepResult

CLEARANCES = (80e-6, 100e-6, 120e-6, 140e-6)


def run_eq45(clearance: float, n_nodes: int = 31, steps: int = 10) -> tuple[Solver, StepResult]:
    s = Solver(Parameters(n_theta=n_nodes, n_phi=n_nodes, clearance=clearance))
    for k in range(1, steps + 1):
        r = s.step(
            eccentricity=[0.0, 1.1 * k / steps, 0.0], omega=[0.0, 0.0, 500.0], dt=0.1 / steps
        )
    return s, r


@pytest.fixture(scope='module')
def study() -> dict[float, tuple[Solver, StepResult]]:
    return {c: run_eq45(c) for c in CLEARANCES}


def test_peak_pressure_grows_and_n_x_falls_with_clearance(study) -> None:
    p_max = [study[c][1].p_max for c in CLEARANCES]
    N_x = [study[c][1].load[0] for c in CLEARANCES]
    assert np.all(np.diff(p_max) > 0), p_max
    assert np.all(np.diff(N_x) < 0), N_x
    assert all(abs(study[c][1].load[2]) < 1e-6 * study[c][1].load[1] for c in CLEARANCES)


def test_film_stays_of_the_same_order(study) -> None:
    h_min = np.array([study[c][1].h_min for c in CLEARANCES])
    assert h_min.max() / h_min.min() < 2.0
    assert np.all(h_min > 10 * Parameters().boundary_layer)  # full film at 500 rad/s


def test_minimum_film_sits_at_the_exit_of_the_deformed_zone(study) -> None:
    for c in CLEARANCES:
        s, r = study[c]
        i = s.grid.theta.size // 2  # rotation plane theta = pi/2
        delta = s.parameters.k_d * r.pressure[i]  # elastic deformation, m
        deformed = np.where(delta > 0.1 * delta.max())[0]
        j_min = int(np.argmin(r.film[i]))
        j_peak = int(np.argmax(r.total_pressure[i]))
        # omega_z > 0 entrains towards +phi: the minimum lies downstream of the peak, at the
        # downstream edge of the deformed zone
        assert j_peak < j_min
        assert abs(j_min - deformed.max()) <= 2, np.degrees(s.grid.phi[[j_min, deformed.max()]])
        # the classic EHL shape: the pressure rises over a wider span than it falls
        rise = j_peak - deformed.min()
        fall = deformed.max() - j_peak
        assert rise >= fall
