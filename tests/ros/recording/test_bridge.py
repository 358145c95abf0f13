"""``hip-mehl bridge``: telemetry lines to topics, malformed lines reported and skipped."""

from __future__ import annotations

import io
import threading
from typing import Any

import numpy as np
import pytest
from geometry_msgs.msg import TwistStamped, WrenchStamped
from hypothesis import given, settings
from hypothesis import strategies as st

from hip_mehl_ros.convert import stamp_ns
from hip_mehl_ros.recording.bridge import parse_lines, run_bridge
from hip_mehl_ros.topics import reliable

STREAM = """t,fx,fy,fz,wx,wy,wz
0.000,10,900,-200,0.1,0.2,1.0
0.010,12,950,-210,0.1,0.2,1.1
0.020,12,oops,-210,0.1,0.2,1.1
0.030,14,1000,-220,0.1,0.2
0.005,14,1000,-220,0.1,0.2,1.2
0.040,16,1100,-230,0.1,0.2,1.3
"""


def test_parse_reports_each_malformed_line_by_number() -> None:
    items = list(parse_lines(io.StringIO(STREAM), 'implant.csv'))
    samples = [i for i in items if not isinstance(i, str)]
    errors = [i for i in items if isinstance(i, str)]
    assert [s.stamp_ns for s in samples] == [0, 10_000_000, 40_000_000]
    assert errors[0].startswith('implant.csv:4: malformed line skipped')
    assert errors[1].startswith('implant.csv:5:') and '6 fields, expected 7' in errors[1]
    assert errors[2].startswith('implant.csv:6:') and 'does not increase' in errors[2]


def test_bridge_publishes_to_a_subscriber(context: Any, spinner: Any) -> None:
    import rclpy

    sub = rclpy.create_node('listener', context=context)
    wrenches: list[Any] = []
    twists: list[Any] = []
    sub.create_subscription(WrenchStamped, '/hip/wrench', wrenches.append, reliable(100))
    sub.create_subscription(TwistStamped, '/hip/twist', twists.append, reliable(100))
    spinner.add(sub)
    errors = io.StringIO()
    result: dict[str, Any] = {}

    def bridge() -> None:
        result['report'] = run_bridge(
            io.StringIO(STREAM),
            source='implant.csv',
            context=context,
            epoch_ns=5_000_000_000,
            errors=errors,
        )

    thread = threading.Thread(target=bridge)
    thread.start()
    spinner.until(lambda: len(wrenches) == 3 and len(twists) == 3)
    thread.join(timeout=20)
    assert result['report'].published == 3 and len(result['report'].skipped) == 3
    assert [stamp_ns(m.header.stamp) for m in wrenches] == [
        5_000_000_000,
        5_010_000_000,
        5_040_000_000,
    ]
    assert [stamp_ns(m.header.stamp) for m in twists] == [
        stamp_ns(m.header.stamp) for m in wrenches
    ]
    assert wrenches[1].wrench.force.y == pytest.approx(950.0) and twists[
        2
    ].twist.angular.z == pytest.approx(1.3)
    assert errors.getvalue().count('malformed line skipped') == 3


# property-based: any stream of lines gives finite, increasing samples or named skips

_field = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.text(alphabet='0123456789.eE+-nafi #', max_size=10),
)
_lines = st.lists(st.lists(_field, max_size=9).map(','.join), max_size=40)


@settings(max_examples=200, deadline=None)
@given(lines=_lines)
def test_random_lines_never_crash_the_bridge(lines: list[str]) -> None:
    last = -1
    for item in parse_lines(lines, 'fuzz'):
        if isinstance(item, str):
            assert item.startswith('fuzz:') and 'malformed line skipped' in item
            continue
        assert item.stamp_ns > last
        last = item.stamp_ns
        assert np.all(np.isfinite(item.force)) and np.all(np.isfinite(item.omega))
