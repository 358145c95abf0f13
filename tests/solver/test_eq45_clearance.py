"""The EHL study of eq. (45): n_y ramped 0 -> 1.1 over 0.1 s, omega_z = 500 rad/s, for
radial clearances of 80-140 um (the paper's Figs. 21-22). Values found are in docs/physics.md."""

from __future__ import annotations

import numpy as np
import pytest

from solver import Parameters, Solver, StepResult
from solver.clearance import CLEARANCES, run_case, table


@pytest.fixture(scope='module')
def study() -> dict[float, tuple[Solver, StepResult]]:
    return {c: run_case(c, nodes=31, steps=10)[1:3] for c in CLEARANCES}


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


def test_the_table_and_the_rotation_plane_profiles() -> None:
    case = run_case(100e-6, nodes=21, steps=5)
    i = 10
    assert np.array_equal(case.pressure, case.result.total_pressure[i])
    assert case.phi_of_h_min > case.phi_of_p_max  # the minimum film lies downstream
    text = table([case])
    assert text.splitlines()[2].startswith('| 100 | ')
    with pytest.raises(ValueError, match='nodes = 20: must be odd'):
        run_case(100e-6, nodes=20)
