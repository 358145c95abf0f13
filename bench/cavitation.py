"""The mass-conserving (JFO) scheme on the 1-D wavy slider against its semi-analytic
solution: errors and observed orders on a ladder of grids.

    python -m bench.cavitation [--nodes 51,101,201,401,801,1601] [--eps 0.5]

Prints a Markdown table: per grid, the Newton updates, the largest pressure error (of
p_max), the error of the content flux, the rupture and reformation points (the first and
last cavitated nodes) against the exact ones, the mean error of the film fraction inside
the cavity, and the spread of the flux over the faces (mass conservation).
"""

from __future__ import annotations

import argparse

import numpy as np

from solver.cavitation.slider import Slider, exact, paper_condition, solve


def main(argv: list[str] | None = None) -> int:
    a = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    a.add_argument('--nodes', default='51,101,201,401,801,1601')
    a.add_argument('--eps', type=float, default=0.5)
    args = a.parse_args(argv)
    s = Slider(eps=args.eps)
    e = exact(s)
    print(
        f'exact: rupture x_c = {e.x_c:.6f} L, reformation x_f = {e.x_f:.6f} L, '
        f'h_c = {e.h_c:.6f} h_0, flux U h_c / 2 = {e.flux:.6f}'
    )
    print(
        '| nodes | updates | p error / p_max | order | flux error | order | first cavitated | '
        'last cavitated | film fraction error (mean, cavity) | flux spread / flux |'
    )
    print('|---|---|---|---|---|---|---|---|---|---|')
    last: tuple[float, float] | None = None
    for n in (int(x) for x in args.nodes.split(',')):
        d = solve(s, n)
        pe = e.pressure(d.x)
        ep = float(np.max(np.abs(d.p - pe)) / pe.max())
        ef = abs(float(d.flux.mean()) - e.flux) / e.flux
        dx = d.x[1] - d.x[0]
        cav = d.x[d.r > 1e-9]
        inside = (d.x > e.x_c + 2 * dx) & (d.x < e.x_f - 2 * dx)
        eth = float(np.mean(np.abs(1 - d.r[inside] - e.film_fraction(d.x[inside]))))
        op, of = (
            ('-', '-')
            if last is None
            else (
                f'{np.log2(last[0] / ep):.2f}',
                f'{np.log2(last[1] / ef):.2f}',
            )
        )
        print(
            f'| {n} | {len(d.history.residual) - 1} | {ep:.2e} | {op} | {ef:.2e} | {of} | '
            f'{cav.min():.4f} | {cav.max():.4f} | {eth:.1e} | '
            f'{np.ptp(d.flux) / abs(d.flux.mean()):.0e} |'
        )
        last = (ep, ef)
    n = max(int(x) for x in args.nodes.split(','))
    d, jfo = paper_condition(s, n), solve(s, n)
    cav = d.x[1:-1][d.p[1:-1] == 0]
    after = d.x > 2 * s.L / 3
    print(
        f"\nthe paper's (38) on the same finite volumes, {n} nodes: p_max "
        f'{d.p.max():.4f} (JFO {jfo.p.max():.4f}, exact {e.pressure(d.x).max():.4f}), '
        f'cavity {cav.min():.4f}-{cav.max():.4f} L (JFO {e.x_c:.4f}-{e.x_f:.4f}), '
        f'pressure peak after the cavity {d.p[after].max():.4f} (JFO {jfo.p[after].max():.4f}), '
        f'flux through the faces {d.flux.min():.4f}-{d.flux.max():.4f} '
        f'(JFO {jfo.flux[0]:.4f} through every face)'
    )
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
