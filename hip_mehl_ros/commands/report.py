"""``hip-mehl report``: figures and an HTML page of a results bag or a sweep."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

NAME = 'report'


def add(sub: Any) -> None:
    """Add the ``report`` subcommand and its arguments to ``sub`` (argparse subparsers)."""
    rep = sub.add_parser('report', help='figures and an HTML page of a results bag or a sweep')
    rep.add_argument('results', type=Path)
    rep.add_argument('--out', type=Path, default=None, help='default <results>/report')


def run(args: argparse.Namespace) -> int:
    from hip_mehl_ros.analysis.report import report
    from hip_mehl_ros.analysis.sweep_report import is_sweep, sweep_report

    page = (sweep_report if is_sweep(args.results) else report)(args.results, args.out)
    print(f'wrote {page} and its figures')
    return 0
