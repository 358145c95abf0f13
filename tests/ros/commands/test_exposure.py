"""Nothing listens beyond this host by default: DDS discovery, the live view's WebSocket and
the sweep's Dask cluster are all on loopback."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from typing import Any

import pytest
from rclpy.parameter import Parameter

from hip_mehl_ros.node.mehl_node import MehlNode
from tests.ros.node.test_node import GRID


def _this_hosts_other_address() -> str | None:
    """An address of this host that is not loopback (none on a machine without a network)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.connect(('192.0.2.1', 9))  # TEST-NET-1: no packet is sent by a UDP connect
            address = s.getsockname()[0]
        except OSError:
            return None
    return None if address.startswith('127.') else address


def test_every_entry_point_keeps_dds_discovery_on_this_host() -> None:
    env = {k: v for k, v in os.environ.items() if k != 'ROS_AUTOMATIC_DISCOVERY_RANGE'}
    code = (
        'import os, hip_mehl_ros.cli, hip_mehl_ros.recording.recorder_process; '
        'print(os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"])'
    )
    out = subprocess.run(
        [sys.executable, '-c', code], env=env, capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == 'LOCALHOST'


def test_the_live_view_listens_on_loopback_only_and_stops_with_the_node(
    context: Any, spinner: Any
) -> None:
    node = MehlNode(
        context=context, parameter_overrides=[*GRID, Parameter('foxglove_port', value=0)]
    )
    view = node.live_view
    assert view is not None
    with socket.create_connection(('127.0.0.1', view.port), timeout=5):
        pass
    other = _this_hosts_other_address()
    if other is not None:
        with pytest.raises(OSError):
            socket.create_connection((other, view.port), timeout=2).close()
    node.close()
    end = time.monotonic() + 10  # the SDK closes its listener on a thread of its own
    while True:
        try:
            socket.create_connection(('127.0.0.1', view.port), timeout=2).close()
        except OSError:
            break
        assert time.monotonic() < end, 'the live view still listens 10 s after the node stopped'
        time.sleep(0.1)
    node.destroy_node()


def test_the_sweeps_local_cluster_and_dashboard_are_on_loopback() -> None:
    from hip_mehl_ros.analysis.sweep import _client

    with _client(None, 1, True) as client:
        assert client.scheduler.address.startswith('tcp://127.0.0.1:')
        assert client.dashboard_link.startswith('http://127.0.0.1:')
        workers = client.scheduler_info()['workers']
        assert workers and all(w.startswith('tcp://127.0.0.1:') for w in workers)
