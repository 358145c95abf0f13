"""The one-pass assembly of the reduced mass-conserving Newton matrix: the bits of the array
expressions it replaces, and the matrix of the reduction it stands for."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from solver.cavitation.fbns import fischer_burmeister, reduction
from solver.cavitation.reduced import assemble, project
from solver.grid import make_grid
from solver.reynolds import pattern_values, stencil_matrix


def _case(seed: int) -> tuple:
    """A 6 x 7 interior grid's stencils and rows, with film, cavity and corner nodes."""
    grid = make_grid(8, 9)
    rng = np.random.default_rng(seed)
    Jp = rng.normal(size=(5, 6, 7)) * 1e-9
    Jr = rng.normal(size=(5, 6, 7)) * 1e-3
    M = rng.normal(size=42) * 1e-6
    a = np.where(rng.uniform(size=42) < 0.5, rng.uniform(0.0, 2.0, 42), 0.0)
    b = np.where(a == 0.0, rng.uniform(0.0, 1.0, 42), 0.0)
    a[:3], b[:3] = 0.0, 0.0  # corners
    b[3:6] = 1e-3  # both nonzero
    phi, da, db = fischer_burmeister(a, b)
    M[a > 0.0] = 0.0  # balanced film rows: their right side a sum of signed zeros
    return grid, Jp, Jr, M, phi, da, db


def _bits(x: np.ndarray) -> np.ndarray:
    """The bit patterns of a float64 array (telling -0.0 from +0.0)."""
    return x.view(np.uint64)


def _balanced_film() -> tuple:
    """All nodes in film and balanced (M = 0, phi = 0), Jp < 0 < Jr: each row's right side
    is a sum of negative zeros, +0.0 when summed from zero as ``bincount`` sums."""
    grid = make_grid(8, 9)
    rng = np.random.default_rng(3)
    Jp, Jr = -rng.uniform(1.0, 2.0, (5, 6, 7)) * 1e-9, rng.uniform(1.0, 2.0, (5, 6, 7)) * 1e-3
    phi, da, db = fischer_burmeister(rng.uniform(0.5, 1.0, 42), np.zeros(42))
    return grid, Jp, Jr, np.zeros(42), phi, da, db


def test_the_bits_of_the_array_expressions() -> None:
    for case in (*(_case(seed) for seed in range(3)), _balanced_film()):
        grid, Jp, Jr, M, phi, da, db = case
        red = reduction(phi, da, db, 1e6)
        vp, vr = pattern_values(Jp), pattern_values(Jr)
        K = vp * red.S_p[grid.cols] + vr * red.S_r[grid.cols]
        b = -M - np.bincount(grid.rows, vp * red.a_p[grid.cols] + vr * red.a_r[grid.cols])
        red2, K2, b2 = assemble(Jp, Jr, M, phi, da, db, 1e6)
        assert all(np.array_equal(_bits(x), _bits(y)) for x, y in zip(red, red2, strict=True))
        assert np.array_equal(_bits(K), _bits(K2))
        assert np.array_equal(_bits(b), _bits(b2))
        assert np.any(b == 0.0)  # rows whose right side is a zero


def test_the_reduced_matrix_is_the_columns_scaled() -> None:
    """``K z = b`` is the balance ``A_p dp + A_r dr = -M`` with ``dp = S_p z + a_p`` and
    ``dr = S_r z + a_r``: for any z the two sides agree."""
    grid, Jp, Jr, M, phi, da, db = _case(7)
    red, K, b = assemble(Jp, Jr, M, phi, da, db, 1e6)
    assert np.any(red.S_p == 1.0) and np.any(red.S_r == 1.0)  # both kinds of node kept
    Ap, Ar = stencil_matrix(grid, Jp), stencil_matrix(grid, Jr)
    Km = sp.csc_matrix((K, (grid.rows, grid.cols)), shape=(42, 42))
    z = np.random.default_rng(8).normal(size=42)
    dp, dr = red.steps(z)
    lhs = Ap @ dp + Ar @ dr + M
    np.testing.assert_allclose(Km @ z - b, lhs, rtol=1e-12, atol=1e-12 * np.max(np.abs(lhs)))


def test_the_projection_is_bounded_at_the_trials_switch_points() -> None:
    """:func:`project` moves a trial point as ``sphere.bounded`` does with the switch points
    at the trial's own eccentricity: contact nodes held just past their switch, film nodes
    free, the pressure in [0, cap] and the cavity fraction in [0, 1]."""
    from solver import Parameters
    from solver.cavitation import sphere
    from solver.newton import switch_points

    P = Parameters(n_theta=9, n_phi=11)
    grid = make_grid(9, 11)
    m = grid.n_unknowns
    rng = np.random.default_rng(11)
    u_w = rng.uniform(0.0, 1e-7, grid.shape)
    normals = grid.r_hat[:, 1:-1, 1:-1].reshape(3, -1)
    wear = u_w[1:-1, 1:-1].ravel()
    held = 0
    for _ in range(5):
        n = np.array([0.0, 1.0, 0.2]) + rng.normal(scale=0.1, size=3)
        p = rng.uniform(-1e5, 3 * P.pressure_cap, m)
        r = rng.uniform(-0.5, 1.5, m)
        x = np.concatenate([p, r, n])
        film = rng.uniform(size=m) < 0.5
        switch = switch_points(P, grid, u_w, n).ravel()
        expected = sphere.bounded(P, x, m, film, switch)
        got = project(P, x, film, normals, wear)
        # to the bit but at contact nodes, whose switch point takes n . r_hat as a BLAS
        # product in switch_points, which may round otherwise on another CPU
        exact = np.concatenate([film, np.ones(m + 3, dtype=bool)])
        assert np.array_equal(_bits(got[exact]), _bits(expected[exact]))
        np.testing.assert_allclose(got[~exact], expected[~exact], rtol=1e-12, atol=0.0)
        held += int(np.sum(got[:m] < np.clip(p, 0.0, P.pressure_cap)))
    assert held > 0  # some contact nodes were held at their switch
