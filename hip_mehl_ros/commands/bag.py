"""``hip-mehl bag``: inspect, export and repair bags."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

NAME = 'bag'


def add(sub: Any) -> None:
    """Add the ``bag`` subcommand and its arguments to ``sub`` (argparse subparsers)."""
    bg = sub.add_parser('bag', help='inspect a bag')
    bsub = bg.add_subparsers(dest='bag_command', required=True)
    bi = bsub.add_parser('info', help='topics, types, counts, time range, metadata')
    bi.add_argument('bag', type=Path)
    bi.add_argument('--json', action='store_true')
    be = bsub.add_parser('echo', help='messages of one topic')
    be.add_argument('bag', type=Path)
    be.add_argument('topic')
    be.add_argument('-n', '--limit', type=int, default=None)
    be.add_argument('--no-arr', action='store_true', help='show arrays as <type[size]>')
    bx = bsub.add_parser('export', help='time series (and fields) of a results bag to .npz')
    bx.add_argument('bag', type=Path)
    bx.add_argument('--out', type=Path, required=True, help='the .npz file to write')
    bx.add_argument('--fields', action='store_true', help='also the pressure, film and wear grids')
    bp = bsub.add_parser('repair', help='recover a bag whose recording process was killed')
    bp.add_argument('bag', type=Path)
    bp.add_argument('--out', type=Path, default=None, help='default: <bag>-repaired')


def run(args: argparse.Namespace) -> int:
    from hip_mehl_ros.recording import bags

    if args.bag_command == 'info':
        data = bags.info(args.bag)
        print(json.dumps(data, indent=1) if args.json else bags.format_info(data))
    elif args.bag_command == 'export':
        data = bags.export(args.bag, args.out, fields=args.fields)
        print(f'wrote {args.out}: {len(data["t"])} steps, arrays {", ".join(sorted(data))}')
    elif args.bag_command == 'repair':
        out, count = bags.repair(args.bag, args.out)
        print(f'recovered {count} messages into {out}')
    else:
        for t, m in bags.echo(args.bag, args.topic, args.limit, arrays=not args.no_arr):
            print(f'--- {t / 1e9:.9f}\n{bags.dumps(m)}')
    return 0
