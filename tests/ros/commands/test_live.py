"""The live path as users wire it: ``hip-mehl node --record`` fed by ``hip-mehl bridge``,
two processes discovering each other on this host; SIGTERM leaves a readable recording."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from hip_mehl_msgs.msg import State

from hip_mehl_ros.recording import bags
from hip_mehl_ros.topics import reliable

HIP_MEHL = [sys.executable, '-c', 'import sys; from hip_mehl_ros.cli import main; sys.exit(main())']


def _write_stream(path: Path, samples: int, garbage_at: int | None = None) -> None:
    """An implant-style CSV stream of ``samples`` lines at 63.7 Hz (one malformed line
    inserted at ``garbage_at``)."""
    rows = ['t,fx,fy,fz,wx,wy,wz']
    rows += [f'{k * 0.0157:.4f},{20 + k},{1200 + 40 * k},-300,0.1,-0.2,1.2' for k in range(samples)]
    if garbage_at is not None:
        rows.insert(garbage_at, 'garbage line')
    path.write_text('\n'.join(rows) + '\n')


def _listen(context: Any, spinner: Any) -> tuple[Any, list[Any]]:
    """A listener node in ``context`` and the /mehl/state messages it receives."""
    import rclpy

    listener = rclpy.create_node('listener', context=context)
    states: list[Any] = []
    listener.create_subscription(State, '/mehl/state', states.append, reliable(100))
    spinner.add(listener)
    return listener, states


def test_bridge_to_node_to_recording(tmp_path: Path, context: Any, spinner: Any) -> None:

    stream = tmp_path / 'implant.csv'
    _write_stream(stream, 8, garbage_at=4)
    record = tmp_path / 'live'
    listener, states = _listen(context, spinner)
    node = subprocess.Popen(
        [
            *HIP_MEHL,
            'node',
            '--param',
            'n_theta=11',
            '--param',
            'n_phi=11',
            '--record',
            str(record),
        ],
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        spinner.until(lambda: listener.count_publishers('/mehl/state') > 0, timeout=30)
        bridge = subprocess.run(
            [*HIP_MEHL, 'bridge', str(stream), '--speed', '0', '--subscribers', '2'],
            capture_output=True,
            text=True,
            timeout=60,
            check=False,
        )
        assert bridge.returncode == 0, bridge.stderr
        assert 'published 8 samples, skipped 1 malformed line(s)' in bridge.stderr
        assert f'{stream}:5: malformed line skipped' in bridge.stderr
        spinner.until(lambda: len(states) == 8, timeout=60)
        assert all(s.converged for s in states)
    finally:
        time.sleep(0.5)  # let the recorder take the last messages
        node.send_signal(signal.SIGTERM)
        _, err = node.communicate(timeout=30)
    assert node.returncode == 0, err
    assert '8 steps, 0 failed' in err
    data = bags.info(record)
    assert data['topics']['/mehl/state']['count'] == 8
    assert data['topics']['/hip/wrench']['count'] == 8
    stamps = [s.stamp_ns for s in bags.read_samples(record)]
    assert stamps == [round(k * 0.0157e9) for k in range(8)]


def test_a_node_killed_hard_leaves_its_recording_closed(
    tmp_path: Path, context: Any, spinner: Any
) -> None:
    """The recorder runs in a process of its own: when the node is killed (SIGKILL), it
    sees its parent go, takes the messages in flight and closes the bag."""

    stream = tmp_path / 'implant.csv'
    _write_stream(stream, 6)
    record = tmp_path / 'live'
    listener, states = _listen(context, spinner)
    node = subprocess.Popen(
        [*HIP_MEHL, 'node', '--grid', '11x11', '--record', str(record)],
        stderr=subprocess.DEVNULL,
    )
    try:
        spinner.until(lambda: listener.count_publishers('/mehl/state') > 0, timeout=30)
        subprocess.run(
            [*HIP_MEHL, 'bridge', str(stream), '--speed', '0', '--subscribers', '2'],
            capture_output=True,
            timeout=60,
            check=True,
        )
        spinner.until(lambda: len(states) == 6, timeout=60)
    finally:
        node.kill()
        node.wait(timeout=30)
    end = time.monotonic() + 30
    while not (record / 'metadata.yaml').exists():
        assert time.monotonic() < end, 'the recording was not closed within 30 s'
        time.sleep(0.1)
    topics = bags.info(record)['topics']
    assert topics['/hip/wrench']['count'] == 6 and topics['/mehl/state']['count'] == 6


@pytest.mark.parametrize(
    'args', [['replay', '/nonexistent/bag'], ['bag', 'echo', '/nonexistent', '/x']]
)
def test_command_line_errors_are_one_line(args: list[str]) -> None:
    out = subprocess.run(
        [*HIP_MEHL, *args], capture_output=True, text=True, timeout=60, check=False
    )
    assert out.returncode == 2
    assert out.stderr.strip().startswith(f'hip-mehl {args[0]}:')
    assert 'not a rosbag2 directory' in out.stderr
    assert 'Traceback' not in out.stderr


def test_interrupted_replay_keeps_a_readable_bag(tmp_path: Path) -> None:
    bag = Path(__file__).resolve().parents[3] / 'bags' / 'subject01-10cycles'
    out = tmp_path / 'partial'
    proc = subprocess.Popen(
        [*HIP_MEHL, 'replay', str(bag), '--grid', '9x9', '--out', str(out)],
        stderr=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    assert proc.stderr is not None
    for line in proc.stderr:  # progress lines: stop once some steps are through
        if line.startswith('[') and int(line[1:].split('/')[0]) >= 70:
            break
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert 'interrupted' in err
    data = bags.info(out)
    answered = data['topics']['/mehl/state']['count']
    # progress reported 70 answers; the recorder may lag by the messages still in flight
    # (the player keeps at most 4 samples outstanding)
    assert 70 - 4 <= answered < 700
    assert data['topics']['/hip/wrench']['count'] >= answered
    assert 'hip_mehl.config' in data['custom_data']
