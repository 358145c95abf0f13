"""Hip-to-cup rotation, eqs. (2)-(3)."""

from __future__ import annotations

import math

import numpy as np

from solver import Parameters, cup_rotation, cup_to_hip, hip_to_cup


def test_cup_rotation_is_proper_orthogonal() -> None:
    Rc = cup_rotation(math.radians(45), math.radians(90))
    assert np.allclose(Rc.T @ Rc, np.eye(3), atol=1e-14)
    assert np.isclose(np.linalg.det(Rc), 1.0)


def test_table_1_angles_reduce_to_a_rotation_about_x() -> None:
    # beta_av = 90 deg: R_z(0) = I, so R_c = R_x(-45 deg) and the cup axis (cup y) lies at
    # 45 deg between proximal (+y) and lateral (+z) in the hip frame.
    Rc = cup_rotation(math.radians(45), math.radians(90))
    axis_in_hip = Rc @ np.array([0.0, 1.0, 0.0])
    assert np.allclose(axis_in_hip, [0.0, math.sqrt(0.5), -math.sqrt(0.5)])


def test_round_trip_and_row_vectors() -> None:
    rng = np.random.default_rng(1)
    v = rng.normal(size=(5, 3))
    a, b = 0.7, 1.1
    assert np.allclose(cup_to_hip(hip_to_cup(v, a, b), a, b), v)
    assert np.allclose(hip_to_cup(v[2], a, b), hip_to_cup(v, a, b)[2])


def test_walking_load_points_into_the_cup() -> None:
    # proximal and medial (z lateral => medial is -z): in the cup frame N_y > 0
    P = Parameters()
    N = hip_to_cup([200.0, 2000.0, -600.0], P.inclination, P.anteversion)
    assert N[1] > 0.5 * np.linalg.norm(N)
