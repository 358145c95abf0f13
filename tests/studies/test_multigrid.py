"""The multigrid of ``studies.multigrid`` on model operators with known behaviour."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from studies.line_relaxation import Sweeps
from studies.multigrid import (
    convergence_factor,
    gmres_iterations,
    held_operator,
    interpolation,
    line_sweep,
    phi_line_sweep,
)
from tests.studies.model_operators import grid_operator


def test_interpolation_is_exact_for_linear_functions_between_rims() -> None:
    # 100 nodes onto 50: the coarse nodes are not fine nodes
    P = interpolation(100, 50)
    xc = np.linspace(0.0, np.pi, 50)[1:-1]
    xf = np.linspace(0.0, np.pi, 100)[1:-1]
    f = lambda x: np.sin(x)  # vanishes on the rims, as the pressure does
    assert np.max(np.abs(P @ f(xc) - f(xf))) < 2e-3  # O(h^2) of the coarse grid
    assert P.shape == (98, 48)


@pytest.mark.parametrize('n', [33, 34])
def test_the_laplacian_converges_at_the_textbook_rate(n: int) -> None:
    A, _, _ = grid_operator(n - 2, 1.0, 1.0)
    point = convergence_factor(A, n, 'point')
    # V(1,1) with lexicographic Gauss-Seidel: about 0.1-0.15 per cycle, for a grid whose
    # intervals halve (33) and one whose do not (34)
    assert point < 0.2
    assert convergence_factor(A, n, 'alternating') < point


def test_held_nodes_are_left_out_of_the_coarse_grid_correction() -> None:
    n = 34
    A, i, j = grid_operator(n - 2, 1.0, 1.0)
    free = ~((abs(i - 10) < 6) & (abs(j - 20) < 6))  # a held square, as a contact zone
    H = held_operator(A, free)
    with_free = convergence_factor(H, n, 'alternating', free)
    assert with_free < 0.2
    assert with_free < convergence_factor(H, n, 'alternating')


def test_gmres_with_one_cycle_per_iteration_reaches_1e_10_in_a_few_iterations() -> None:
    A, _, _ = grid_operator(32, 1.0, 1.0)
    # a V(1,1) cycle reduces the residual by about 0.02: 1e-10 in some 6-7 iterations
    assert 0 < gmres_iterations(A, 34, 'alternating') <= 10


def test_the_compiled_line_sweeps_are_line_gauss_seidel() -> None:
    m = 20
    A, i, j = grid_operator(m, 1.5, 0.5)  # unsymmetric, as a Couette term makes it
    rng = np.random.default_rng(1)
    A = sp.csr_matrix(A + sp.diags(rng.uniform(-0.5, 0.5, m * m)))  # variable diagonal
    b, x0 = rng.standard_normal(m * m), rng.standard_normal(m * m)
    sweeps = Sweeps(A, i, j)
    csr = (A.indptr, A.indices, A.data)
    for kind, order, line, position in (
        ('phi', np.arange(m * m), i, j),
        ('theta', np.lexsort((i, j)), j, i),
    ):
        expected = sweeps.relax(kind, x0, b)
        got = line_sweep(*csr, x0.copy(), b, order, line, position)
        assert np.max(np.abs(got - expected)) < 1e-12 * np.max(np.abs(expected))
    # the 5-point kernel: centre, theta-, theta+, phi-, phi+ couplings of each row
    D = A.todense().A
    k = np.arange(m * m).reshape(m, m)
    J5 = np.zeros((5, m, m))
    J5[0] = D[k, k]
    J5[1, 1:] = D[k[1:], k[:-1]]
    J5[2, :-1] = D[k[:-1], k[1:]]
    J5[3, :, 1:] = D[k[:, 1:], k[:, :-1]]
    J5[4, :, :-1] = D[k[:, :-1], k[:, 1:]]
    got = phi_line_sweep(J5, x0.copy().reshape(m, m), b.reshape(m, m)).ravel()
    assert np.max(np.abs(got - sweeps.relax('phi', x0, b))) < 1e-12 * np.max(np.abs(got))
