"""A :class:`~hip_mehl_ros.recording.recorder.Recorder` in a process of its own, for live runs.

In one process, the recorder's callbacks, the node's callbacks and the solver thread share
one interpreter lock: at a sustained 1 kHz the executor cannot take the messages as fast as
they come and the middleware's keep-last queues overflow (``python -m bench.load``). In a
process of its own (as ``ros2 bag record`` is) the recorder keeps up, and it closes its bag
properly when the parent ends however it ends: by :meth:`RecorderProcess.close`, by an
exception, or killed (it sees its parent go and closes after the messages in flight).

``hip-mehl replay`` keeps its recorder in process: the player waits for the answers (flow
control), so nothing overflows there.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import queue
import signal
import time
from collections import Counter
from pathlib import Path
from typing import Any

from hip_mehl_ros.errors import HipMehlError

START_TIMEOUT = 60.0
"""s for the recording process to start and subscribe."""
QUIET_S = 0.5
"""On close, the recording process stops once no message came for this long (s)."""


def _record(
    path: str,
    depth: int,
    custom: dict[str, str],
    commands: Any,
    replies: Any,
    ready: Any,
    done: Any,
    parent: int,
    durable_inputs: bool,
) -> None:
    """The recording process: record until told to stop (or the parent is gone), then
    until the messages in flight are in, and close the bag."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    from hip_mehl_ros.env import ensure_ros_environment

    ensure_ros_environment()
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from hip_mehl_ros.recording.recorder import Recorder, recorded_topics
    from hip_mehl_ros.session import live_executor

    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    recorder = Recorder(
        path, recorded_topics(depth, durable_inputs), context=context, custom_data=custom
    )
    executor = live_executor(context)
    executor.add_node(recorder)
    ready.set()
    stopping = False
    total, quiet_since = 0, time.monotonic()
    try:
        while True:
            executor.spin_once(timeout_sec=0.02)
            stop = False
            while True:
                try:
                    cmd = commands.get_nowait()
                except queue.Empty:
                    break
                if cmd[0] == 'custom':
                    recorder.set_custom_data(cmd[1], cmd[2])
                elif cmd[0] == 'publishers':
                    replies.put(recorder.publisher_counts())
                else:
                    stop = True
            stop = stop or os.getppid() != parent  # the parent is gone (killed)
            now, seen = time.monotonic(), sum(recorder.counts.values())
            if stop and not stopping:
                # keep what is in flight: the quiet time counts from the stop at the
                # earliest (the last answers of a killed node may still be on their way)
                stopping, quiet_since = True, now
            if seen != total:
                total, quiet_since = seen, now
            if stopping and now - quiet_since >= QUIET_S:
                late = recorder.take_pending()
                if late:
                    recorder.get_logger().warning(
                        f'{late} messages were received but not delivered by the executor; '
                        'taken and recorded before the bag closed'
                    )
                break
    finally:
        recorder.close()
        done.put((dict(recorder.counts), recorder.answers_without_input))
        recorder.destroy_node()
        rclpy.try_shutdown(context=context)


class RecorderProcess:
    """Record every topic of a run (:func:`~hip_mehl_ros.recording.recorder.recorded_topics`,
    with ``durable_inputs``) into ``path`` from a child process; ``close`` returns when the
    bag is closed."""

    def __init__(
        self,
        path: str | Path,
        depth: int,
        custom_data: dict[str, str],
        durable_inputs: bool = False,
    ) -> None:
        self.path = Path(path)
        ctx = mp.get_context('spawn')
        self._commands = ctx.Queue()
        self._replies = ctx.Queue()
        self._done = ctx.Queue()
        ready = ctx.Event()
        self._proc = ctx.Process(
            target=_record,
            args=(
                str(path),
                depth,
                dict(custom_data),
                self._commands,
                self._replies,
                ready,
                self._done,
                os.getpid(),
                durable_inputs,
            ),
            name='hip_mehl-recorder',
            daemon=False,
        )
        self._proc.start()
        end = time.monotonic() + START_TIMEOUT
        while not ready.wait(0.1):
            if not self._proc.is_alive() or time.monotonic() > end:
                self._proc.kill()
                msg = f'{path}: the recording process did not start (exit {self._proc.exitcode})'
                raise HipMehlError(msg)
        self.counts: Counter[str] = Counter()
        """Messages recorded per topic (known after :meth:`close`)."""
        self.answers_without_input = 0
        """Answers whose inputs are not in the bag (known after :meth:`close`; see
        :attr:`~hip_mehl_ros.recording.recorder.Recorder.answers_without_input`)."""
        self._closed = False

    def set_custom_data(self, key: str, value: str) -> None:
        """Store ``key: value`` in the bag's metadata (written when it closes)."""
        self._commands.put(('custom', key, value))

    def publisher_counts(self, timeout: float = 10.0) -> dict[str, int]:
        """Publishers matched by the recording process's subscription of each topic,
        {topic: count}. Discovery runs both ways: a source that sees the recorder subscribe
        can publish before the recorder has matched it, and such samples are not recorded;
        a source that waits until its topics count here loses none."""
        if self._closed or not self._proc.is_alive():
            msg = f'{self.path}: the recording process is not running'
            raise HipMehlError(msg)
        self._commands.put(('publishers',))
        try:
            counts: dict[str, int] = self._replies.get(timeout=timeout)
        except queue.Empty:
            msg = f'{self.path}: the recording process did not answer within {timeout:g} s'
            raise HipMehlError(msg) from None
        return counts

    def close(self, timeout: float = 60.0) -> None:
        """Stop after the messages in flight and close the bag (idempotent)."""
        if self._closed:
            return
        self._closed = True
        if self._proc.is_alive():
            self._commands.put(('stop',))
        try:
            counts, self.answers_without_input = self._done.get(timeout=timeout)
            self.counts = Counter(counts)
        except queue.Empty:
            self._proc.kill()
            msg = f'{self.path}: the recording process did not close within {timeout:g} s'
            raise HipMehlError(msg) from None
        self._proc.join(timeout)

    def destroy_node(self) -> None:
        """So that :func:`hip_mehl_ros.session.ros_session` can tear it down with the nodes."""
        self.close()
