"""``hip-mehl make-bag``: write an input bag from gait data."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from solver.gait import SOURCES

NAME = 'make-bag'


def add(sub: Any) -> None:
    """Add the ``make-bag`` subcommand and its arguments to ``sub`` (argparse subparsers)."""
    mb = sub.add_parser('make-bag', help='write an input bag from gait data')
    mb.add_argument('--source', choices=SOURCES, default='opensim-subject01')
    mb.add_argument('--cycles', type=int, default=1)
    mb.add_argument(
        '--rate', type=int, default=70, help='samples per cycle (default 70, the paper)'
    )
    mb.add_argument('--period', type=float, default=None, help='cycle period, s')
    mb.add_argument('--side', choices=('right', 'left'), default='right')
    mb.add_argument(
        '--load',
        choices=('subject01', 'iso14242'),
        default='subject01',
        help='load paired with opensim-normal',
    )
    mb.add_argument('--csv', type=Path, help='the user file for --source csv')
    mb.add_argument('--columns', default='', help='quantity=column,... for --source csv')
    mb.add_argument('--load-unit', choices=('N', '%BW'), default='N')
    mb.add_argument('--body-weight', type=float, default=None, help='N, with --load-unit %%BW')
    mb.add_argument('--angle-unit', choices=('deg', 'rad'), default='deg')
    mb.add_argument('--time-unit', choices=('s', 'ms'), default='s')
    mb.add_argument('--axes', default='x,y,z', help='hip axes from file axes, e.g. -z,x,y')
    mb.add_argument('--out', type=Path, default=None)


def run(args: argparse.Namespace) -> int:
    from hip_mehl_ros.recording.bags import write_input_bag
    from solver.gait import make_cycle

    options = None
    if args.source == 'csv':
        columns = dict(item.split('=', 1) for item in args.columns.split(',') if item)
        options = {
            'columns': columns,
            'load_unit': args.load_unit,
            'body_weight': args.body_weight,
            'angle_unit': args.angle_unit,
            'time_unit': args.time_unit,
            'axes': args.axes,
        }
    cycle = make_cycle(
        args.source,
        samples_per_cycle=args.rate,
        cycles=args.cycles,
        period=args.period,
        side=args.side,
        load=args.load,
        csv_path=args.csv,
        csv_options=options,
    )
    out = (
        args.out
        or Path('bags') / f'{args.source}-{args.cycles}cycle{"s" if args.cycles > 1 else ""}'
    )
    write_input_bag(cycle, out)
    skipped = int(cycle.extra.get('skipped_lines', '0'))
    print(
        f'wrote {out}: {cycle.time.size} samples, {args.cycles} cycle(s) of {cycle.period:.4f} s'
        + (f', {skipped} malformed line(s) skipped' if skipped else '')
    )
    return 0
