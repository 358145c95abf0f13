"""Fixtures of the ROS tests: a fresh rclpy Context per test, and a spin helper."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from typing import Any

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor


@pytest.fixture
def context() -> Iterator[Any]:
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


class Spinner:
    """Spin nodes of one context until a condition holds."""

    def __init__(self, context: Any) -> None:
        self.executor = SingleThreadedExecutor(context=context)
        self.nodes: list[Any] = []

    def add(self, *nodes: Any) -> None:
        for n in nodes:
            self.executor.add_node(n)
            self.nodes.append(n)

    def until(self, condition: Callable[[], bool], timeout: float = 20.0) -> None:
        end = time.monotonic() + timeout
        while not condition():
            assert time.monotonic() < end, 'timed out'
            self.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        for n in self.nodes:
            n.destroy_node()
        self.executor.shutdown()


@pytest.fixture
def spinner(context: Any) -> Iterator[Spinner]:
    s = Spinner(context)
    try:
        yield s
    finally:
        s.close()
