"""``hip-mehl sweep``: a design or patient sweep of solver cases on Dask."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from hip_mehl_ros.errors import HipMehlError

NAME = 'sweep'


def add(sub: Any) -> None:
    """Add the ``sweep`` subcommand and its arguments to ``sub`` (argparse subparsers)."""
    sw = sub.add_parser('sweep', help='a design or patient sweep of solver cases on Dask')
    sw.add_argument('spec', type=Path, help='the sweep spec (TOML), e.g. sweeps/clearance.toml')
    sw.add_argument(
        '--scheduler', default=None, help='a Dask scheduler address (default: a LocalCluster)'
    )
    sw.add_argument(
        '--workers', type=int, default=None, help='LocalCluster workers (default: cores)'
    )
    sw.add_argument('--quiet', action='store_true', help='no progress lines')


def run(args: argparse.Namespace) -> int:
    from hip_mehl_ros.analysis.sweep import run_sweep
    from hip_mehl_ros.analysis.sweep_spec import load_spec

    if args.workers is not None and args.workers < 1:
        msg = f'--workers {args.workers}: need at least 1'
        raise HipMehlError(msg)
    spec = load_spec(args.spec)
    rows = run_sweep(
        spec,
        scheduler=args.scheduler,
        workers=args.workers,
        progress=None if args.quiet else sys.stderr,
    )
    failed = [r for r in rows if r['status'] != 'ok']
    print(
        f'{len(rows) - len(failed)} of {len(rows)} cases done, {len(failed)} failed: '
        f'{spec.out / "results.parquet"}'
    )
    return 0
