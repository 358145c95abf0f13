"""``hip-mehl bridge``: publish an implant data stream (CSV lines) as the input topics."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.session import ros_session

NAME = 'bridge'


def add(sub: Any) -> None:
    """Add the ``bridge`` subcommand and its arguments to ``sub`` (argparse subparsers)."""
    br = sub.add_parser('bridge', help='publish an implant data stream (CSV lines) as topics')
    br.add_argument(
        'file', nargs='?', type=Path, help='replay a file at its own timestamps (default: stdin)'
    )
    br.add_argument(
        '--speed', type=float, default=1.0, help='file replay speed; 0 = as fast as possible'
    )
    br.add_argument(
        '--epoch', type=float, default=0.0, help='seconds added to the stream time for stamps'
    )
    br.add_argument(
        '--subscribers',
        type=int,
        default=1,
        help='wait for this many subscribers before the first sample (a node with --record is 2)',
    )


def run(args: argparse.Namespace) -> int:
    from hip_mehl_ros.recording.bridge import run_bridge

    with ros_session() as (context, _):
        epoch = round(args.epoch * 1e9)
        if args.file:
            try:
                stream = args.file.open()
            except OSError as exc:
                msg = f'{args.file}: cannot read ({exc.strerror})'
                raise HipMehlError(msg) from None
            with stream:
                report = run_bridge(
                    stream,
                    source=str(args.file),
                    context=context,
                    realtime=True,
                    speed=args.speed,
                    epoch_ns=epoch,
                    subscribers=args.subscribers,
                )
        else:
            report = run_bridge(
                sys.stdin,
                source='<stdin>',
                context=context,
                epoch_ns=epoch,
                subscribers=args.subscribers,
            )
    print(
        f'hip-mehl bridge: published {report.published} samples, '
        f'skipped {len(report.skipped)} malformed line(s)',
        file=sys.stderr,
    )
    return 0
