"""``hip-mehl bridge``: an instrumented-implant style stream to ``/hip/wrench`` + ``/hip/twist``.

The stream is lines of CSV, ``t, fx, fy, fz, wx, wy, wz``: time (s), the force of the head
on the cup (N) and the angular velocity of the femur relative to the pelvis (rad/s), hip
frame. A header line and ``#`` comments are allowed. From stdin, each line is published as it
arrives; from a file, lines are replayed at their own timestamps (``speed`` x real time, or
as fast as the subscribers take them with ``speed = 0``). Header stamps are
``epoch + t``. Malformed lines are reported with their line number and skipped.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Iterable, Iterator
from typing import Any, NamedTuple, TextIO

import numpy as np

from hip_mehl_ros import convert
from hip_mehl_ros.errors import HipMehlError


class BridgeReport(NamedTuple):
    published: int
    skipped: tuple[str, ...]


def parse_lines(lines: Iterable[str], source: str = '<stdin>') -> Iterator[convert.Sample | str]:
    """Samples of a stream, and for each malformed line a message naming its number."""
    last_ns = -1
    for number, line in enumerate(lines, start=1):
        text = line.strip()
        if not text or text.startswith('#'):
            continue
        fields = [f.strip() for f in text.replace(';', ',').replace('\t', ',').split(',')]
        if number == 1 and not _is_number(fields[0]):
            continue  # header
        try:
            if len(fields) != 7:
                msg = f'{len(fields)} fields, expected 7 (t, fx, fy, fz, wx, wy, wz)'
                raise ValueError(msg)
            values = [float(f) for f in fields]
            if not all(math.isfinite(v) for v in values):
                msg = 'non-finite value'
                raise ValueError(msg)
            if values[0] < 0:
                msg = f't = {values[0]:g} s is before the stream began (t >= 0; --epoch shifts it)'
                raise ValueError(msg)
            ns = round(values[0] * 1e9)
            if ns <= last_ns:  # on the stamps' nanosecond clock
                msg = f't = {values[0]:g} s does not increase (previous {last_ns / 1e9:g} s)'
                raise ValueError(msg)
        except ValueError as exc:
            yield f'{source}:{number}: malformed line skipped ({exc}): {text[:60]!r}'
            continue
        last_ns = ns
        yield convert.Sample(ns, np.array(values[1:4]), np.array(values[4:7]))


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


SETTLE_S = 0.5
"""s the number of subscribers must stay the same before the bridge starts publishing."""


def run_bridge(
    stream: TextIO,
    *,
    source: str,
    context: Any = None,
    realtime: bool = False,
    speed: float = 1.0,
    epoch_ns: int = 0,
    errors: TextIO = sys.stderr,
    wait_for_subscribers: float = 30.0,
    subscribers: int = 1,
) -> BridgeReport:
    """Publish a stream; returns how many samples went out and what was skipped.

    Before the first sample it waits (at most ``wait_for_subscribers`` s) for ``subscribers``
    subscriptions on both topics and then until their number has not changed for
    :data:`SETTLE_S` (a node and its recorder are separate processes, discovered one after
    the other).
    """
    import rclpy
    from geometry_msgs.msg import TwistStamped, WrenchStamped

    from hip_mehl_ros.topics import reliable

    node = rclpy.create_node('hip_mehl_bridge', context=context)
    skipped: list[str] = []
    published = 0
    try:
        wp = node.create_publisher(WrenchStamped, '/hip/wrench', reliable(1000))
        tp = node.create_publisher(TwistStamped, '/hip/twist', reliable(1000))
        end = time.monotonic() + wait_for_subscribers
        seen, since = -1, time.monotonic()
        while time.monotonic() < end:
            count = min(wp.get_subscription_count(), tp.get_subscription_count())
            if count != seen:
                seen, since = count, time.monotonic()
            if count >= subscribers and time.monotonic() - since >= SETTLE_S:
                break
            time.sleep(0.02)
        t_first: int | None = None
        wall_first = 0.0
        for item in parse_lines(stream, source):
            if isinstance(item, str):
                skipped.append(item)
                errors.write(item + '\n')
                continue
            if realtime and speed > 0:
                if t_first is None:
                    t_first, wall_first = item.stamp_ns, time.monotonic()
                delay = wall_first + (item.stamp_ns - t_first) / 1e9 / speed - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
            sample = item._replace(stamp_ns=item.stamp_ns + epoch_ns)
            w, t = convert.input_messages(sample)
            wp.publish(w)
            tp.publish(t)
            published += 1
        if published == 0:
            msg = f'{source}: no valid samples'
            raise HipMehlError(msg)
        from rclpy.duration import Duration

        for pub in (wp, tp):  # reliable: do not leave while subscribers still miss samples
            pub.wait_for_all_acked(Duration(seconds=10))
    finally:
        node.destroy_node()
    return BridgeReport(published, tuple(skipped))
