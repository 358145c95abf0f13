"""One rclpy context and its nodes, torn down in the right order whatever happens."""

from __future__ import annotations

import signal
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from hip_mehl_ros.env import ensure_ros_environment


@contextmanager
def ros_session() -> Iterator[tuple[Any, list[Any]]]:
    """``(context, nodes)``: a fresh initialised context, and a list to add nodes to.

    On exit, also by an exception or Ctrl-C, recordings are closed first (their bags stay
    readable), then every node is destroyed and the context shut down. rclpy's own signal
    handlers are not installed: SIGINT and SIGTERM reach Python (as KeyboardInterrupt, see
    :func:`interruptible`), so the teardown above runs.
    """
    ensure_ros_environment()
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    nodes: list[Any] = []
    try:
        yield context, nodes
    finally:
        for n in nodes:
            close = getattr(n, 'close', None)
            if callable(close):
                close()
        for n in nodes:
            n.destroy_node()
        rclpy.try_shutdown(context=context)


def _raise_interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def interruptible() -> None:
    """Make SIGTERM behave like Ctrl-C (KeyboardInterrupt) in this process."""
    signal.signal(signal.SIGTERM, _raise_interrupt)


def spin_until_interrupted(executor: Any, slice_s: float = 0.2) -> None:
    """Spin in short slices, so that a signal is handled within ``slice_s``."""
    try:
        while True:
            executor.spin_once(timeout_sec=slice_s)
    except KeyboardInterrupt:
        return
