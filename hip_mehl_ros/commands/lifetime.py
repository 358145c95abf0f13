"""``hip-mehl lifetime``: years of wear of a gait bag, the worn cup fed back by cycle jumping."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from hip_mehl_ros.commands.options import GRID_HELP, SOLVER_PARAM, params, parse_grid
from hip_mehl_ros.session import interruptible

NAME = 'lifetime'


def add(sub: Any) -> None:
    """Add the ``lifetime`` subcommand and its arguments to ``sub`` (argparse subparsers)."""
    lt = sub.add_parser(
        'lifetime', help='years of wear of a gait bag, the worn cup fed back (cycle jumping)'
    )
    lt.add_argument('bag', type=Path, help='an input bag; its first gait cycle is used')
    lt.add_argument('--years', type=float, default=10.0, help='years to walk (default 10)')
    lt.add_argument(
        '--cycles-per-year', type=float, default=1e6, help='gait cycles a year (default 1e6)'
    )
    lt.add_argument(
        '--profile',
        type=Path,
        default=None,
        help='activity profile as wear-rate takes it (default Orendurff et al. 2008); its '
        'run-in after rests makes a year more wear than continuous walking',
    )
    lt.add_argument(
        '--continuous', action='store_true', help='continuous walking, no profile (no run-in)'
    )
    lt.add_argument(
        '--grid', type=parse_grid, default=None, help=GRID_HELP + "; default the node's"
    )
    lt.add_argument('--param', **SOLVER_PARAM)
    lt.add_argument(
        '--depth-step',
        type=float,
        default=None,
        metavar='UM',
        help='the most any node wears in one jump, um (default 2.5)',
    )
    lt.add_argument(
        '--out', type=Path, default=None, help='the run directory (default results/lifetime/<bag>)'
    )
    lt.add_argument('--fresh', action='store_true', help='start over instead of going on')
    lt.add_argument('--cache', type=Path, default=None, help="the run-in cache, as wear-rate's")
    lt.add_argument('--json', action='store_true', help='machine-readable result on stdout')
    lt.add_argument('--quiet', action='store_true', help='no progress lines')


def run(args: argparse.Namespace) -> int:
    from hip_mehl_ros.analysis.lifetime import run as run_lifetime
    from solver import Parameters, settings
    from solver.activity import load_profile
    from solver.lifetime import DEPTH_STEP

    setting = {**settings.DEFAULT, **params(args.param, solver_only=True), **(args.grid or {})}
    P = Parameters(**setting)
    profile = None if args.continuous else load_profile(args.profile)
    out = args.out or Path('results') / 'lifetime' / args.bag.name
    interruptible()
    result = run_lifetime(
        args.bag,
        P,
        years=args.years,
        cycles_per_year=args.cycles_per_year,
        profile=profile,
        out=out,
        depth_step=DEPTH_STEP if args.depth_step is None else args.depth_step * 1e-6,
        fresh=args.fresh,
        cache=args.cache,
        progress=None if args.quiet else sys.stderr,
    )
    if args.json:
        print(json.dumps({**result.to_json(), 'out': str(out)}, indent=1))
    else:
        print(result.text())
        print(f'run:                {out} (lifetime.json, lifetime.png)')
    return 0
