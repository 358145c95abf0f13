"""Wear studies of the README: one subject01 cycle per grid, time step and tolerance.

    python -m bench.wear grids [--grids 21,41,61,81,101]
    python -m bench.wear steps [--grid 41] [--steps-per-cycle 35,70,140,280,560]
    python -m bench.wear tolerance [--grid 21] [--tols 1e-2,1e-3,1e-4]

Each run plays one subject01 cycle (separated start, Table 1 parameters) and reports the
annual wear rate of eq. (44) from the wear volume of the cycle, the fraction of steps with
no node in contact, and the linear solves. ``tolerance`` runs both algorithms.
"""

from __future__ import annotations

import argparse
import sys
from typing import NamedTuple

import numpy as np

from solver.gait import cup_frame_inputs


class CycleWear(NamedTuple):
    annual_rate: float
    """mm^3/year, eq. (44)."""
    full_film_fraction: float
    linear_solves: int
    factorizations: int


def cycle_wear(n: int, samples: int, algorithm: str = 'coupled', tol_N: float = 1e-2) -> CycleWear:
    """One subject01 cycle of ``samples`` steps on ``n x n`` nodes."""
    from solver import Parameters, Solver, annual_wear_rate

    P = Parameters(n_theta=n, n_phi=n, algorithm=algorithm, tol_N=tol_N)
    N, W, dt = cup_frame_inputs(P, samples_per_cycle=samples)
    s = Solver(P)
    results = [s.step(load=N[k], omega=W[k], dt=dt) for k in range(samples)]
    return CycleWear(
        annual_wear_rate(results[-1].wear_volume),
        float(np.mean([r.full_film for r in results])),
        sum(r.linear_solves for r in results),
        sum(r.factorizations for r in results),
    )


def _ints(text: str) -> list[int]:
    return [int(x) for x in text.split(',')]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog='python -m bench.wear',
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = p.add_subparsers(dest='study', required=True)
    g = sub.add_parser('grids')
    g.add_argument('--grids', default='21,41,61,81,101')
    t = sub.add_parser('steps')
    t.add_argument('--grid', type=int, default=41)
    t.add_argument('--steps-per-cycle', default='35,70,140,280,560')
    o = sub.add_parser('tolerance')
    o.add_argument('--grid', type=int, default=21)
    o.add_argument('--tols', default='1e-2,1e-3,1e-4')
    args = p.parse_args(argv)
    if args.study == 'grids':
        print('| grid | mm^3/year | full-film fraction | linear solves |\n|---|---|---|---|')
        for n in _ints(args.grids):
            w = cycle_wear(n, 70)
            print(
                f'| {n} x {n} | {w.annual_rate:.3g} | {w.full_film_fraction:.2f} '
                f'| {w.linear_solves} |',
                flush=True,
            )
    elif args.study == 'steps':
        print('| steps per cycle | mm^3/year | full-film fraction |\n|---|---|---|')
        for k in _ints(args.steps_per_cycle):
            w = cycle_wear(args.grid, k)
            print(f'| {k} | {w.annual_rate:.3f} | {w.full_film_fraction:.2f} |', flush=True)
    else:
        print('| tol_N | coupled | reference | difference | linear solves coupled / reference |')
        print('|---|---|---|---|---|')
        for tol in (float(x) for x in args.tols.split(',')):
            a = cycle_wear(args.grid, 70, 'coupled', tol)
            b = cycle_wear(args.grid, 70, 'reference', tol)
            diff = abs(a.annual_rate - b.annual_rate) / b.annual_rate
            print(
                f'| {tol:g} | {a.annual_rate:.3f} | {b.annual_rate:.3f} | {diff:.1%} '
                f'| {a.linear_solves} / {b.linear_solves} |',
                flush=True,
            )
    return 0


if __name__ == '__main__':
    sys.exit(main())
