"""``hip-mehl replay``: replay a bag through the node and record the results."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from hip_mehl_ros.commands.options import FOXGLOVE, GRID_HELP, START_STATE, params, parse_grid
from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.session import interruptible
from solver import ALGORITHMS

NAME = 'replay'


def add(sub: Any) -> None:
    """Add the ``replay`` subcommand and its arguments to ``sub`` (argparse subparsers)."""
    rp = sub.add_parser('replay', help='replay a bag through the node and record the results')
    rp.add_argument('bag', type=Path)
    rp.add_argument(
        '--out', type=Path, default=None, help='results dir (default results/<bag>-<time>)'
    )
    rp.add_argument('--grid', type=parse_grid, default=None, help=GRID_HELP)
    rp.add_argument('--algorithm', choices=ALGORITHMS, default=None)
    rp.add_argument(
        '--param',
        action='append',
        default=[],
        metavar='NAME=VALUE',
        help='any node or solver parameter, repeatable',
    )
    rp.add_argument('--quiet', action='store_true', help='no progress lines')
    rp.add_argument('--foxglove', **FOXGLOVE)
    rp.add_argument(
        '--resume',
        type=Path,
        default=None,
        metavar='CHECKPOINT',
        help='continue a stopped or killed replay from its checkpoint (--param checkpoint=...), '
        'skipping the samples it solved',
    )
    rp.add_argument('--start-state', **START_STATE)
    rp.add_argument(
        '--rate',
        default=None,
        metavar='X',
        help='play the bag at X times its recorded speed (1: as recorded, to watch it live); '
        'default: as fast as the node answers',
    )


def run(args: argparse.Namespace) -> int:
    from hip_mehl_ros.recording.replay import replay

    # the solver in a process of its own, as the live node has it, unless asked otherwise:
    # the recording and the publishing then run beside the solve instead of between its
    # updates (the same answers, to the bit)
    overrides = {'solver_process': True, **params(args.param)}
    if args.grid:
        overrides.update(args.grid)
    if args.algorithm:
        overrides['algorithm'] = args.algorithm
    if args.foxglove is not None:
        overrides['foxglove_port'] = args.foxglove
    rate = None
    if args.rate is not None:
        try:
            rate = float(args.rate)
        except ValueError:
            rate = math.nan
        if not (math.isfinite(rate) and rate > 0):
            msg = f'--rate {args.rate}: must be a positive number (1 is the recorded speed)'
            raise HipMehlError(msg)
    if args.start_state is not None and args.resume is not None:
        msg = '--start-state and --resume: give one (a resume continues its own state)'
        raise HipMehlError(msg)
    interruptible()
    summary = replay(
        args.bag,
        out=args.out,
        overrides=overrides,
        progress=None if args.quiet else sys.stderr,
        resume=args.resume,
        start_state=args.start_state,
        rate=rate,
    )
    print(summary.text())
    return 0 if summary.solved else 1
