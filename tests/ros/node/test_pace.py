"""The real-time factor and when it says so."""

from __future__ import annotations

import math

import pytest

from hip_mehl_ros.node.pace import PACE_SAMPLES, Pace


def test_the_factor_is_the_mean_step_over_the_mean_period() -> None:
    pace = Pace()
    assert math.isnan(pace.update(0.01, math.nan))  # the first sample has no period
    assert pace.update(0.03, 0.02) == pytest.approx(0.02 / 0.02)
    assert pace.update(0.05, 0.02) == pytest.approx(0.03 / 0.02)


def test_it_averages_over_the_last_cycle_only() -> None:
    pace = Pace()
    for _ in range(PACE_SAMPLES):
        pace.update(1.0, 0.01)
    for _ in range(PACE_SAMPLES):
        factor = pace.update(0.005, 0.01)
    assert factor == pytest.approx(0.5)


def test_crossing_is_said_once_until_it_falls_below_09() -> None:
    pace = Pace()
    assert [pace.crossed(f) for f in (0.5, 1.2, 1.5, 0.95, 1.1, 0.8, 1.01)] == [
        False,
        True,
        False,
        False,
        False,
        False,
        True,
    ]
