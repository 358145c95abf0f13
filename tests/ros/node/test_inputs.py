"""A paired sample as the solver takes it: the cup frame, the checks, the time step."""

from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import TwistStamped, WrenchStamped

from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.node.inputs import check_order, cup_frame, time_step
from solver import Parameters, hip_to_cup


def _messages(ns: int, force: tuple[float, float, float], frame: str = 'hip') -> tuple:
    w, t = WrenchStamped(), TwistStamped()
    for m in (w, t):
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(ns, 1_000_000_000)
        m.header.frame_id = frame
    w.wrench.force.x, w.wrench.force.y, w.wrench.force.z = force
    t.twist.angular.x, t.twist.angular.y, t.twist.angular.z = (0.1, 0.2, 1.5)
    return w, t


def test_the_first_sample_and_a_dropout_take_first_dt() -> None:
    first = time_step(5_000_000_000, None, 0.0157, 0.25)
    assert first.dt == 0.0157 and math.isnan(first.gap) and not first.dropout
    step = time_step(5_017_600_000, 5_000_000_000, 0.0157, 0.25)
    assert step.dt == pytest.approx(0.0176) and not step.dropout
    gap = time_step(6_000_000_000, 5_000_000_000, 0.0157, 0.25)
    assert gap.dropout and gap.dt == 0.0157 and gap.gap == pytest.approx(1.0)


def test_a_sample_goes_into_the_cup_frame_of_the_parameters() -> None:
    P = Parameters(inclination=math.radians(50.0), anteversion=math.radians(10.0))
    w, t = _messages(1_000_000_000, (100.0, -1500.0, 200.0))
    N, omega = cup_frame(w, t, 'hip', 20000.0, P)
    expected = hip_to_cup(np.array([100.0, -1500.0, 200.0]), P.inclination, P.anteversion)
    assert np.allclose(N, expected)
    assert np.isclose(np.linalg.norm(omega), np.linalg.norm([0.1, 0.2, 1.5]))


def test_an_overload_a_wrong_frame_and_a_stale_stamp_are_refused_by_name() -> None:
    P = Parameters()
    w, t = _messages(2_000_000_000, (0.0, -30000.0, 0.0))
    with pytest.raises(HipMehlError, match=r'above max_load = 20000 N'):
        cup_frame(w, t, 'hip', 20000.0, P)
    w, t = _messages(2_000_000_000, (0.0, -1000.0, 0.0), frame='femur')
    with pytest.raises(HipMehlError, match='femur'):
        cup_frame(w, t, 'hip', 20000.0, P)
    with pytest.raises(HipMehlError, match='does not follow the previous sample'):
        check_order(2_000_000_000, 2_000_000_000)
    check_order(2_000_000_001, 2_000_000_000)
    check_order(5, None)
