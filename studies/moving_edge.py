"""The fluid's load beside a moving contact: the swinging plateau case on nodes refined about
its edges, rung by rung, and on even nodes.

    python -m studies.moving_edge [--swing 0.5e-3] [--speed 1e-3] [--period 0.4]
                                  [--dt 0.01] [--rungs 0 5] [--coarse 51]
                                  [--even 401 1601] [--record FILE]

The case is :mod:`solver.cavitation.swing` (the plateau of ``e = 1.2 c``, the sliding speed
``--speed`` m/s reciprocating over ``--period`` s, the contact's centre ``--swing`` m to
either side), one period of backward-Euler steps of ``--dt`` s (10 ms: 40 steps) from the
drained start. Rung
``k`` of the refined ladder is ``--coarse`` nodes (51: 880 um) refined ``4 + k`` levels
about the edges with a reach of ``4 2^k`` cells a level
(:func:`solver.cavitation.swing.refined`): from one rung to the next the spacing halves at
every distance from an edge, as refining an even grid halves it everywhere. ``--even`` adds
even grids. Prints per grid the finest spacing, the mean nodes a step, the time means of the
fluid's and the contact's load (N/m), the wear integral, the steps taken again in halves and
the wall time. With ``--record`` each grid's result is appended to that file (JSON lines) as
it is made, and grids already there are not run again: a ladder stopped part way resumes.
Rung 5 (1.7 um, about 3400 nodes) takes about a minute, rung 6 two.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from solver import Parameters
from solver.cavitation.plateau import Plateau
from solver.cavitation.swing import Swing, even, march, refined

COARSE = 51
"""Nodes of the refined ladder's coarse grid over the arc unless told."""
DT = 0.01
"""The time step unless told, s: 40 steps over the swing's period."""


def rung(k: int) -> tuple[int, int]:
    """The levels and the reach of rung ``k`` of the refined ladder."""
    return 4 + k, 4 * 2**k


def run(
    case: Plateau, swing: Swing, grid: tuple[str, int], dt: float, coarse: int = COARSE
) -> dict[str, Any]:
    """One grid of the study, ``('refined', k)`` on ``coarse`` nodes or ``('even', n)``,
    over one period in steps of ``dt`` s; its row."""
    kind, size = grid
    L = np.pi * case.P.cup_radius
    if kind == 'refined':
        levels, reach = rung(size)
        nodes = refined(case, swing, coarse, levels, reach)
        finest = L / (coarse - 1) / 2**levels
    else:
        nodes, finest = even(case, size), L / (size - 1)
    start = time.perf_counter()
    rec = march(case, swing, nodes, dt, round(swing.T / dt))
    return {
        'swing': swing.A,
        'speed': case.U,
        'period': swing.T,
        'dt': dt,
        'kind': kind,
        'size': size,
        'coarse': coarse if kind == 'refined' else 0,
        'finest_um': finest * 1e6,
        'nodes': rec.nodes,
        'fluid': rec.fluid,
        'contact': rec.contact,
        'wear': rec.wear,
        'retries': rec.retries,
        'seconds': time.perf_counter() - start,
        'fluid_steps': [round(float(v), 3) for v in rec.fluid_steps],
    }


def recorded(path: Path | None) -> list[dict[str, Any]]:
    """The rows of a record file (none if there is no file)."""
    if path is None or not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def _study(row: dict[str, Any]) -> tuple[int, float, float, float, float]:
    """What a recorded row was run with besides its grid: the coarse nodes under a rung,
    the swing's amplitude, the sliding speed, the period and the step."""
    return row['coarse'], row['swing'], row['speed'], row['period'], row['dt']


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog='python -m studies.moving_edge', description=__doc__)
    parser.add_argument('--swing', type=float, default=0.5e-3, help='amplitude, m')
    parser.add_argument('--speed', type=float, default=1e-3, help='sliding amplitude, m/s')
    parser.add_argument('--period', type=float, default=0.4, help='s')
    parser.add_argument('--dt', type=float, default=DT, help='time step, s')
    parser.add_argument('--coarse', type=int, default=COARSE, help='refined ladder')
    parser.add_argument('--rungs', type=int, nargs=2, default=(0, 5), metavar=('FIRST', 'LAST'))
    parser.add_argument('--even', type=int, nargs='*', default=[], metavar='N')
    parser.add_argument('--record', type=Path, default=None, help='JSON lines, resumed')
    args = parser.parse_args(argv)
    case = Plateau(Parameters(), e=1.2, U=args.speed)
    swing = Swing(A=args.swing, T=args.period)
    rows = recorded(args.record)
    grids = [('refined', k) for k in range(args.rungs[0], args.rungs[1] + 1)]
    grids += [('even', n) for n in args.even]
    steps = round(swing.T / args.dt)
    print(
        f'swing {swing.A * 1e3:g} mm, sliding {case.U * 1e3:g} mm/s, period {swing.T:g} s, '
        f'{steps} steps of {args.dt:g} s'
    )
    print('grid          finest um   nodes   fluid N/m  contact N/m     wear  retries     s')
    for grid in grids:
        coarse = args.coarse if grid[0] == 'refined' else 0
        key = (*grid, coarse, swing.A, case.U, swing.T, args.dt)
        done = [r for r in rows if (r['kind'], r['size'], *_study(r)) == key]
        row = done[0] if done else run(case, swing, grid, args.dt, args.coarse)
        if not done and args.record is not None:
            with args.record.open('a') as f:
                f.write(json.dumps(row) + '\n')
        name = f'{grid[0]} {grid[1]}'
        print(
            f'{name:12s} {row["finest_um"]:10.2f} {row["nodes"]:7.0f} {row["fluid"]:11.1f} '
            f'{row["contact"]:12.1f} {row["wear"]:8.3f} {row["retries"]:8d} '
            f'{row["seconds"]:5.0f}' + ('  (recorded)' if done else '')
        )


if __name__ == '__main__':
    main()
