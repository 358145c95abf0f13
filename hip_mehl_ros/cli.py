"""``hip-mehl``: make-bag, replay, node, report, wear-rate, periodic, lifetime, sweep, study
clearance, bag info|echo|export|repair, bridge.

Each command is a module of :mod:`hip_mehl_ros.commands` with its arguments (``add``) and
its work (``run``); this module only gathers them.
"""

from __future__ import annotations

import argparse
import sys

from hip_mehl_ros.commands import (
    bag,
    bridge,
    lifetime,
    make_bag,
    node,
    periodic,
    replay,
    report,
    study,
    sweep,
    wear_rate,
)
from hip_mehl_ros.env import ensure_ros_environment
from hip_mehl_ros.errors import HipMehlError
from solver import SolverError

COMMANDS = {
    m.NAME: m
    for m in (
        make_bag,
        replay,
        node,
        report,
        wear_rate,
        periodic,
        lifetime,
        sweep,
        study,
        bag,
        bridge,
    )
}
"""The commands by name, in the order ``hip-mehl --help`` lists them."""


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='hip-mehl', description=__doc__.split('\n\n')[0])
    sub = p.add_subparsers(dest='command', required=True)
    for command in COMMANDS.values():
        command.add(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        ensure_ros_environment()
        return int(COMMANDS[args.command].run(args))
    except (HipMehlError, SolverError) as exc:
        print(f'hip-mehl {args.command}: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'hip-mehl {args.command}: interrupted', file=sys.stderr)
        return 130
