"""The node's annual projections: the last cycle (eq. (44)) and the stream as walked."""

from __future__ import annotations

import math

import pytest

from hip_mehl_ros.node.projection import Activity, WalkingProjection


def _feed(p: WalkingProjection, seconds: float, omega: float, volume: float) -> float:
    rate = math.nan
    for _ in range(round(seconds / 0.1)):
        rate = p.update(0.1, omega, volume, 1.0, rest_omega=0.05, rest_min=2.0)
    return rate


def test_rests_are_not_walking_time_and_turning_points_are() -> None:
    p = WalkingProjection()
    assert math.isnan(_feed(p, 1.0, 0.0, 0.0))  # still 1 s from the start: no walking yet
    _feed(p, 1.0, 1.5, 1e-15)  # walk 1 s
    _feed(p, 0.5, 0.01, 1e-15)  # a turning point: 0.5 s still, shorter than a rest
    _feed(p, 1.0, 1.5, 2e-15)  # walk 1 s
    _feed(p, 30.0, 0.0, 2e-15)  # a rest of 30 s
    rate = _feed(p, 0.5, 1.5, 3e-15)  # walk again
    a = p.activity
    # the 1 s and 0.5 s of stillness are shorter than a rest (2 s): walking time; 30 s is a rest
    assert a.rests == 1
    assert a.walking_s == pytest.approx(1.0 + 1.0 + 0.5 + 1.0 + 0.5)
    assert rate == pytest.approx(3e-15 / a.walking_s * 1.0 * 1e6 * 1e9)


def test_it_continues_from_its_activity() -> None:
    a = WalkingProjection()
    _feed(a, 3.0, 0.0, 0.0)
    _feed(a, 1.0, 2.0, 1e-15)
    b = WalkingProjection(Activity(*a.activity))
    assert _feed(a, 1.0, 2.0, 2e-15) == _feed(b, 1.0, 2.0, 2e-15)
