"""``hip-mehl node``: run the node alone, for live data (optionally recording it)."""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

from hip_mehl_ros.commands.options import FOXGLOVE, GRID_HELP, START_STATE, params, parse_grid
from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.session import interruptible, ros_session, spin_for, spin_until_interrupted

NAME = 'node'
DRAIN_S = 0.5
"""Spin this long (s) after a live node stops, so that a recorder takes the last answers."""
RECORDER_TIMEOUT = 30.0
"""s for the recording process to subscribe to every output of the node."""


def add(sub: Any) -> None:
    """Add the ``node`` subcommand and its arguments to ``sub`` (argparse subparsers)."""
    nd = sub.add_parser('node', help='run the node alone, for live data')
    nd.add_argument('--grid', type=parse_grid, default=None, help=GRID_HELP)
    nd.add_argument('--param', action='append', default=[], metavar='NAME=VALUE')
    nd.add_argument('--foxglove', **FOXGLOVE)
    nd.add_argument('--record', type=Path, default=None, help='also record inputs and outputs here')
    nd.add_argument(
        '--checkpoint',
        type=Path,
        default=None,
        help='continue from this file if it exists; write it every checkpoint_every steps and on '
        'stop',
    )
    nd.add_argument('--start-state', **START_STATE)


def run(args: argparse.Namespace) -> int:
    from rclpy.parameter import Parameter

    from hip_mehl_ros.node.checkpoint import keep_initial_state
    from hip_mehl_ros.node.mehl_node import MehlNode
    from hip_mehl_ros.recording.recorder_process import RecorderProcess
    from hip_mehl_ros.session import live_executor

    # the live node: the solver in a process of its own unless asked otherwise
    values = {'solver_process': True, **params(args.param)}
    if args.grid:
        values.update(args.grid)
    if args.checkpoint is not None:
        values['checkpoint'] = str(args.checkpoint)
    if args.foxglove is not None:
        values['foxglove_port'] = args.foxglove
    if args.start_state is not None and not args.start_state.is_file():
        msg = f'--start-state {args.start_state}: no such file'
        raise HipMehlError(msg)
    interruptible()
    with tempfile.TemporaryDirectory() as scratch, ros_session() as (context, nodes):
        if args.start_state is not None:
            if args.checkpoint is None:  # a copy: the node writes its checkpoint on stop
                values['checkpoint'] = shutil.copy(args.start_state, scratch)
            elif not args.checkpoint.exists():  # a checkpoint of its own wins once written
                shutil.copy(args.start_state, args.checkpoint)
        overrides = [Parameter(k, value=v) for k, v in values.items()]
        node = MehlNode(
            context=context, parameter_overrides=overrides, hold=args.record is not None
        )
        nodes.append(node)
        executor = live_executor(context)
        executor.add_node(node)
        if args.record:
            config = json.dumps(node.config(), sort_keys=True)
            depth = int(node.get_parameter('qos_depth').value)
            recorder = RecorderProcess(args.record, depth, {'hip_mehl.config': config})
            nodes.insert(0, recorder)  # closed after the node's last answers (see below)
            if node.resumed is not None:
                keep_initial_state(args.record, node.resumed, recorder)
            node.wait_for_subscribers(executor, RECORDER_TIMEOUT)
        print(
            'hip-mehl node: waiting for /hip/wrench and /hip/twist (Ctrl-C to stop)',
            file=sys.stderr,
        )
        spin_until_interrupted(executor)
        node.close()  # the step in progress ends; its answers reach the recorder:
        spin_for(executor, DRAIN_S)
        summary = f'hip-mehl node: {node.steps} steps, {node.failures} failed'
        if args.record:
            recorder.close()
            if recorder.answers_without_input:
                summary += (
                    f'; {recorder.answers_without_input} answered samples have no input in '
                    f'{args.record} (their publisher began before the recorder had matched it)'
                )
        print(summary, file=sys.stderr)
    return 0
