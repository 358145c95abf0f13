"""Play input samples to the node over real ROS topics, with flow control.

At most ``window`` samples are in flight: the next pair is published only when the node has
answered (on ``/mehl/state``) enough of the earlier ones. Together with reliable QoS deeper
than the window, no sample is dropped however slow the solver is.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

from geometry_msgs.msg import TwistStamped, WrenchStamped
from hip_mehl_msgs.msg import State
from rclpy.node import Node

from hip_mehl_ros import convert
from hip_mehl_ros.topics import STATE_TOPIC, reliable

PACE_S = 0.002
"""Period of the pacing timer of a replay at a rate, s."""


class Answers:
    """What a replay's summary needs of the ``/mehl/state`` answers, kept as running
    figures: memory does not grow with the number of answers (a 1000-cycle replay kept
    every message before, 90 MB)."""

    def __init__(self) -> None:
        self.count = 0
        self.converged = 0
        self.unpaired = 0
        """Answered as an unpaired wrench or twist (no partner of its stamp)."""
        self.foreign = 0
        """Answered as a sample in another frame than the input frame."""
        self.full_film = 0
        self.retries = 0
        self.p_max = float('nan')
        self.p_max_time = float('nan')
        self.h_min = float('nan')
        self.last: Any = None

    def add(self, m: Any) -> None:
        self.count += 1
        self.last = m
        if not m.converged:
            self.unpaired += m.error.startswith('unpaired')
            self.foreign += 'frame_id' in m.error
            return
        self.converged += 1
        self.full_film += m.regime == m.REGIME_FULL_FILM
        self.retries += int(m.retries)
        if not self.p_max >= m.p_max:  # also the first (NaN)
            self.p_max, self.p_max_time = m.p_max, convert.stamp_ns(m.header.stamp) / 1e9
        if not self.h_min <= m.h_min:
            self.h_min = m.h_min


class Player(Node):
    """Publishes recorded inputs on ``/hip/wrench`` and ``/hip/twist`` as they were: a stamp
    with both messages is a sample, a stamp with one is published alone (the node answers it
    as unpaired once a later pair forms), frame_ids as recorded."""

    def __init__(
        self,
        inputs: Sequence[convert.Input],
        *,
        context: Any = None,
        window: int = 4,
        depth: int = 1000,
        rate: float | None = None,
    ) -> None:
        super().__init__('hip_mehl_player', context=context)
        self.inputs = list(inputs)
        self.rate = rate
        """Play at this many times the recorded speed (None: as fast as the node answers)."""
        self.behind_s = 0.0
        """With ``rate``: the most a sample was published after its time, s (the node was
        slower than the rate; the window held it back, nothing is dropped)."""
        self._t0: float | None = None
        paired = [i for i, x in enumerate(self.inputs) if x.paired]
        self.expected = paired[-1] + 1 if paired else 0
        """Stamps the node answers: unpaired ones after the last pair have nothing to
        answer them (:attr:`unanswered`)."""
        self.window = max(1, min(window, depth // 2))
        self.sent = 0
        self._unpaired_sent = 0
        self.answered = 0
        self.answers = Answers()
        self._wrench = self.create_publisher(WrenchStamped, '/hip/wrench', reliable(depth))
        self._twist = self.create_publisher(TwistStamped, '/hip/twist', reliable(depth))
        self.create_subscription(State, STATE_TOPIC, self._on_state, reliable(depth))
        if rate is not None:
            self.create_timer(PACE_S, self.pump)

    @property
    def unanswered(self) -> int:
        """Unpaired stamps after the bag's last pair."""
        return len(self.inputs) - self.expected

    @property
    def published(self) -> tuple[int, int]:
        """Wrench and twist messages published so far."""
        sent = self.inputs[: self.sent]
        return sum(x.force is not None for x in sent), sum(x.omega is not None for x in sent)

    @property
    def done(self) -> bool:
        return self.answered >= self.expected and self.sent >= len(self.inputs)

    def connected(self) -> bool:
        """True when the node subscribes to both inputs and publishes the state."""
        return (
            self._wrench.get_subscription_count() > 0
            and self._twist.get_subscription_count() > 0
            and self.count_publishers(STATE_TOPIC) > 0
        )

    def pump(self) -> None:
        """Publish inputs while fewer than ``window`` await an answer."""
        while self.sent < len(self.inputs) and (
            self._in_flight() < self.window or self.sent >= self.expected
        ):
            if self.rate is not None:
                now = time.monotonic()
                if self._t0 is None:
                    self._t0 = now
                due = self._t0 + (self.inputs[self.sent].stamp_ns - self.inputs[0].stamp_ns) / (
                    1e9 * self.rate
                )
                if now < due:
                    return
                self.behind_s = max(self.behind_s, now - due)
            self._unpaired_sent += not self.inputs[self.sent].paired
            w, t = convert.recorded_input_messages(self.inputs[self.sent])
            if w is not None:
                self._wrench.publish(w)
            if t is not None:
                self._twist.publish(t)
            self.sent += 1

    def _in_flight(self) -> int:
        """Pairs sent and not answered yet (an unpaired stamp is answered only when a later
        pair forms, so it does not hold the window)."""
        return (self.sent - self._unpaired_sent) - (self.answered - self.answers.unpaired)

    def _on_state(self, m: Any) -> None:
        self.answered += 1
        self.answers.add(m)
        self.pump()
