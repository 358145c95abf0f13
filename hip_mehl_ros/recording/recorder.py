"""Record topics into a rosbag2 MCAP directory, losslessly and without deserialising.

Messages arrive serialised (``raw=True``) and are written as they are. The log time of a
message with a header is its header stamp (read from the CDR bytes), so a results bag is
the same whatever the wall clock did; other messages get the latest stamp seen.

A recording is reproducible only if every answered sample has its inputs in it. DDS matches
a publisher with the node and with the recorder separately, so a publisher that begins at
once can reach the node first: the recorder counts the answers whose inputs it lacks, logs
them and writes the count into the bag's metadata (``hip_mehl.answers_without_input``).
"""

from __future__ import annotations

import struct
import time
from array import array
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
from rclpy.node import Node
from rclpy.qos import QoSProfile

from hip_mehl_ros.convert import message_class
from hip_mehl_ros.recording.bags import open_writer
from hip_mehl_ros.topics import (
    CONFIG_TOPIC,
    INPUT_DEPTH,
    OUTPUT_TOPICS,
    RECORDER_NAME,
    STATE_TOPIC,
    TWIST_TOPIC,
    TWIST_TYPE,
    WRENCH_TOPIC,
    WRENCH_TYPE,
    durable,
    latched,
    reliable,
)
from hip_mehl_ros.typestore import typestore

HEADERLESS = {'std_msgs/msg/String'}
CHECK_WINDOW = 300_000
"""Answers the recorder checks for their inputs at a time: it keeps the stamps of up to this
many answers and of the inputs of the last this many samples (about 12 MB), so an answer
whose input came more than this many samples before it (a backlog deeper than the node's
default ``max_backlog``) would be counted as lacking it."""


def recorded_topics(depth: int, durable_inputs: bool = False) -> dict[str, tuple[str, QoSProfile]]:
    """Everything a run records: the two input topics and every output of the node.

    With ``durable_inputs`` the inputs are subscribed transient-local: only a durable
    source matches them, and its samples published before the match are recorded too."""
    depth_in = max(depth, INPUT_DEPTH)
    inputs = durable(depth_in) if durable_inputs else reliable(depth_in)
    topics = {WRENCH_TOPIC: (WRENCH_TYPE, inputs), TWIST_TOPIC: (TWIST_TYPE, inputs)}
    for topic, kind in OUTPUT_TOPICS.items():
        topics[topic] = (kind, latched() if topic == CONFIG_TOPIC else reliable(depth))
    return topics


def cdr_stamp_ns(raw: bytes) -> int:
    """Header stamp of a serialised stamped message: the first field after the 4-byte
    encapsulation (little- or big-endian CDR), ns."""
    endian = '<' if raw[1] in (1, 3) else '>'
    sec, nanosec = struct.unpack_from(f'{endian}iI', raw, 4)
    return sec * 1_000_000_000 + nanosec


CHUNK_SECONDS = 1.0
"""The longest a written message waits in memory (s): the MCAP chunk in progress is closed
and flushed to the file at least this often, as well as at 1 MiB, so a recording killed
hard (SIGKILL, power loss) loses at most about this much (``bag repair`` recovers the
rest)."""


def close_chunk_if_due(writer: Any, last_close: float, now: float) -> float:
    """Close and flush ``writer``'s pending MCAP chunk when it holds messages and
    :data:`CHUNK_SECONDS` have passed since ``last_close`` (monotonic s); returns the time of
    the last close. A writer without an MCAP chunk (another storage) is left alone."""
    storage = getattr(writer, 'storage', None)
    chunk = getattr(storage, 'chunk', None)
    if now - last_close < CHUNK_SECONDS or chunk is None or not chunk.msgs:
        return last_close
    storage.close_chunk()  # type: ignore[union-attr]
    storage.bio.flush()  # type: ignore[union-attr]
    return now


class Recorder(Node):
    """Subscribes ``topics`` ({topic: (type, qos)}) and writes every message to ``path``."""

    def __init__(
        self,
        path: str | Path,
        topics: dict[str, tuple[str, QoSProfile]],
        *,
        context: Any = None,
        custom_data: dict[str, str] | None = None,
    ) -> None:
        super().__init__(RECORDER_NAME, context=context)

        self.path = Path(path)
        self.counts: Counter[str] = Counter()
        self.answers_without_input = 0
        """Answers (/mehl/state) whose sample has neither input in the bag (known after
        :meth:`close`; also in the bag's metadata when not 0)."""
        self._input_stamps = array('q')
        self._answer_stamps = array('q')
        self._store = typestore()
        self._writer = open_writer(self.path)
        self._last_ns = 0
        self._custom = dict(custom_data or {})
        self._conns = {}
        self._writes: dict[str, Any] = {}
        self._subs_by_topic: dict[str, Any] = {}
        self._chunk_closed = time.monotonic()
        self.create_timer(CHUNK_SECONDS, self._flush)
        for topic, (kind, qos) in topics.items():
            self._conns[topic] = self._writer.add_connection(topic, kind, typestore=self._store)
            self._writes[topic] = self._callback(topic, kind)
            self._subs_by_topic[topic] = self.create_subscription(
                message_class(kind), topic, self._writes[topic], qos, raw=True
            )

    def publisher_counts(self) -> dict[str, int]:
        """Publishers matched by each recorded topic's subscription, {topic: count}: a
        sample a source publishes before its topic counts here may not be recorded."""
        return {topic: sub.get_publisher_count() for topic, sub in self._subs_by_topic.items()}

    def take_pending(self) -> int:
        """Take and write every message still held by a subscription, bypassing the
        executor; returns how many there were. Before a close: an executor that missed a
        message's event would otherwise leave it unread, and out of the bag."""
        taken = 0
        for topic, sub in self._subs_by_topic.items():
            while True:
                with sub.handle:
                    got = sub.handle.take_message(sub.msg_type, sub.raw)
                if got is None:
                    break
                self._writes[topic](got[0])
                taken += 1
        return taken

    def _callback(self, topic: str, kind: str) -> Any:
        conn = self._conns[topic]
        stamped = kind not in HEADERLESS
        is_input, is_answer = topic in (WRENCH_TOPIC, TWIST_TOPIC), topic == STATE_TOPIC

        def write(raw: bytes) -> None:
            ns = cdr_stamp_ns(raw) if stamped else self._last_ns
            self._last_ns = max(self._last_ns, ns)
            self._writer.write(conn, ns, bytes(raw))
            self.counts[topic] += 1
            if is_input:
                self._input_stamps.append(ns)
                if len(self._input_stamps) > 4 * CHECK_WINDOW:
                    del self._input_stamps[: -2 * CHECK_WINDOW]
            elif is_answer:
                self._answer_stamps.append(ns)
                if len(self._answer_stamps) >= CHECK_WINDOW:
                    self._check_answers(final=False)
            self._flush()

        return write

    def _flush(self) -> None:
        if self._writer is not None:
            self._chunk_closed = close_chunk_if_due(
                self._writer, self._chunk_closed, time.monotonic()
            )

    def set_custom_data(self, key: str, value: str) -> None:
        """Store ``key: value`` in the bag's metadata (written on :meth:`close`)."""
        self._custom[key] = value

    def _check_answers(self, final: bool) -> None:
        """Count the answered stamps kept so far with neither a wrench nor a twist of theirs
        recorded (their inputs reached the node but not the recorder: a publisher that began
        before the recorder matched it), and let them go. Before the close, an answer newer
        than every input recorded waits for the next check (its input may still be on its
        way)."""
        inputs = np.unique(np.asarray(self._input_stamps))
        answers = np.unique(np.asarray(self._answer_stamps))
        wait = np.zeros(answers.shape, dtype=bool)
        if not final and inputs.size:
            wait = answers > inputs[-1]
            if np.count_nonzero(wait) >= CHECK_WINDOW // 2:  # the inputs stopped coming
                wait[:] = False
        missing = ~np.isin(answers[~wait], inputs)
        self.answers_without_input += int(np.count_nonzero(missing))
        self._answer_stamps = array('q', answers[wait].tolist())

    def close(self) -> None:
        """Write metadata and close the bag (idempotent). Answers whose inputs are not in
        the bag are counted in ``hip_mehl.answers_without_input`` and logged."""
        if self._writer is None:
            return
        self._check_answers(final=True)
        if self.answers_without_input:
            self._custom['hip_mehl.answers_without_input'] = str(self.answers_without_input)
            self.get_logger().warning(
                f'{self.path}: {self.answers_without_input} answered samples have no input in '
                'the recording (their publisher began before the recorder had matched it): '
                'a replay of it lacks them'
            )
        for key, value in self._custom.items():
            self._writer.set_custom_data(key, value)
        self._writer.close()
        self._writer = None
