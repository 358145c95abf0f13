"""How far the paper's projected-Newton answer (38) is from the complementarity solution.

    python -m bench.fixed_point [--grid 50] [--steps 5,20,35,50]

Plays the subject01 gait (70 steps per cycle, tol_N = 1e-3) with the default algorithm and,
at each listed step, solves the complementarity problem ``p >= 0, R <= 0, p R = 0`` at the
converged eccentricity with an active-set Newton started from the (38) answer. Prints, per
step: cavitated nodes of both, the Reynolds residual of the (38) answer away from and next to
the cavitation boundary (relative to its row scale ``|J| |p|``), the load, p_max and h_min of
the complementarity solution relative to the (38) answer, and the eccentricity change that
would carry the same load again (through the bordered Schur complement). This is what fast
EHL solvers (projected relaxation, multigrid) converge to; README, "Benchmarks".
"""

from __future__ import annotations

import argparse

import numpy as np
import scipy.sparse.linalg as spla


def compare(n: int, steps: list[int]) -> list[str]:
    """One table row per step in ``steps``."""
    from bench.gait_steps import gait_steps
    from solver.newton import relative_change
    from solver.reynolds import load_derivatives, residual_d_dn

    rows = []
    for k, s, prob, r in gait_steps(n, steps):
        e, dt = r.eccentricity, prob.dt
        p = r.pressure
        st = prob.evaluate(p, e)
        N38 = prob.load(st)
        # the residual of the (38) answer, relative to |J| |p| per row
        R = prob.residual(p, st)
        J = prob.jacobian(p, st)
        x = p[1:-1, 1:-1].ravel()
        rel = np.abs(R) / np.maximum(abs(J).sum(axis=1).A.ravel() * np.maximum(x, 1.0), 1e-300)
        cav = (x <= 0).reshape(n - 2, n - 2)
        near = np.zeros_like(cav)
        near[1:, :] |= cav[:-1, :]
        near[:-1, :] |= cav[1:, :]
        near[:, 1:] |= cav[:, :-1]
        near[:, :-1] |= cav[:, 1:]
        near = near.ravel() & (x > 0)
        far = (x > 0) & ~near
        # active-set Newton on p >= 0, R <= 0, p R = 0 at the same eccentricity
        q, sq = p, st
        updates, change = 0, np.inf
        while change >= 1e-10 and updates < 100:
            updates += 1
            Rq = prob.residual(q, sq)
            xq = q[1:-1, 1:-1].ravel()
            free = np.nonzero((xq > 0) | (Rq > 0))[0]
            Jq = prob.jacobian(q, sq)
            step = np.zeros_like(xq)
            step[free] = spla.spsolve(Jq[free][:, free].tocsc(), -Rq[free])
            values = np.where((xq > 0) | (Rq > 0), xq + step, 0.0)
            q_new = prob.with_interior(q, values, sq)
            sq_new = prob.evaluate(q_new, e)
            change = relative_change(sq_new.p_t, sq.p_t)
            q, sq = q_new, sq_new
        xq = q[1:-1, 1:-1].ravel()
        Nc = prob.load(sq)
        X = prob.factorize(q, sq).solve(residual_d_dn(s.grid, prob.R, dt, sq, q))
        dN_dp, dN_dn = load_derivatives(s.grid, prob.R, sq)
        dn = np.linalg.solve(dN_dn - (dN_dp * (xq > 0)) @ X, N38 - Nc)
        rows.append(
            f'| {k} | {int(cav.sum())} | {int(np.sum(xq <= 0))} | {updates} '
            f'| {np.median(rel[far]):.1e} | {np.median(rel[near]):.1e} / {rel[near].max():.1e} '
            f'| {np.linalg.norm(Nc - N38) / np.linalg.norm(N38):.1e} '
            f'| {np.max(sq.p_t) / r.p_max - 1:+.1e} | {np.min(sq.h) / r.h_min - 1:+.1e} '
            f'| {np.linalg.norm(dn) / np.linalg.norm(e):.1e} |'
        )
    return rows


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--grid', type=int, default=50, help='nodes per direction')
    ap.add_argument('--steps', default='5,20,35,50', help='gait steps to compare (0-based)')
    a = ap.parse_args(argv)
    print(f'{a.grid} x {a.grid} nodes, subject01, 70 steps per cycle, tol_N = 1e-3')
    print(
        '| step | cavitated (38) | cavitated (LCP) | LCP updates | R (38), far: median '
        '| R (38), next to cavitation: median / max | load | p_max | h_min | eccentricity to '
        're-carry the load |'
    )
    print('|---|---|---|---|---|---|---|---|---|---|')
    for row in compare(a.grid, [int(k) for k in a.steps.split(',')]):
        print(row)


if __name__ == '__main__':
    main()
