"""The static-pattern LU: its fill is the exact fill, its solves are those of a pivoted LU,
and a matrix it cannot factorise without pivoting goes to SuperLU."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from solver import Parameters, sparse_lu
from solver.grid import _five_point_pattern, make_grid
from solver.linear import factorize
from solver.newton import StepProblem
from solver.reynolds import jacobian_data


def _dense_fill(A: np.ndarray) -> np.ndarray:
    """Nonzero structure of the unpivoted LU of a dense matrix (Doolittle, in place)."""
    F = A.copy()
    for k in range(F.shape[0]):
        F[k + 1 :, k] /= F[k, k]
        F[k + 1 :, k + 1 :] -= np.outer(F[k + 1 :, k], F[k, k + 1 :])
    return F != 0.0


def test_fill_is_the_fill_of_elimination() -> None:
    rows, cols = _five_point_pattern(6, 7)
    m = 42
    perm = np.random.default_rng(3).permutation(m)  # any symmetric order
    rng = np.random.default_rng(4)
    A = np.zeros((m, m))
    A[perm[rows], perm[cols]] = rng.uniform(0.5, 1.5, rows.size) * np.where(rows == cols, 8, -1)
    pat = sparse_lu.symbolic(perm[rows], perm[cols], m)
    structure = np.zeros((m, m), dtype=bool)
    counts = np.diff(pat.indptr).astype(np.int64)
    structure[np.repeat(np.arange(m), counts), pat.indices.astype(np.int64)] = True
    assert np.array_equal(structure, _dense_fill(A))
    assert np.array_equal(pat.indices[pat.diag], np.arange(m))


def test_solves_match_a_dense_solve() -> None:
    rows, cols = _five_point_pattern(9, 8)
    m = 72
    rng = np.random.default_rng(5)
    a = rng.normal(size=rows.size) + np.where(rows == cols, 6.0, 0.0)  # not symmetric
    A = sp.coo_matrix((a, (rows, cols)), shape=(m, m)).toarray()
    lu, ok = sparse_lu.factorize(sparse_lu.symbolic(rows, cols, m), a)
    assert ok
    B = rng.normal(size=(m, 3))
    B0 = B.copy()
    np.testing.assert_allclose(lu.solve(B), np.linalg.solve(A, B), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(lu.solve(B[:, 0]), np.linalg.solve(A, B[:, 0]), rtol=1e-12)
    assert np.array_equal(B, B0)  # the right side is not overwritten


@pytest.mark.parametrize('k', [1, 3, 4, 6, 9])
def test_solve_of_many_columns_is_each_column_solved(k: int) -> None:
    """The substitution takes four columns at a time and the rest one by one: any number of
    right sides gives each column's own solve, to the bit, in any order of the columns."""
    rows, cols = _five_point_pattern(7, 9)
    m = 63
    rng = np.random.default_rng(8)
    a = rng.normal(size=rows.size) + np.where(rows == cols, 6.0, 0.0)
    lu, ok = sparse_lu.factorize(sparse_lu.symbolic(rows, cols, m), a)
    assert ok
    perm = rng.permutation(m)
    B = rng.normal(size=(m, k))
    X = lu.solve(B, perm)
    for c in range(k):
        assert np.array_equal(X[:, c], lu.solve(B[:, c], perm))
    assert np.array_equal(X[:, ::-1], lu.solve(B[:, ::-1].copy(), perm))
    F = sp.coo_matrix((a, (rows, cols)), shape=(m, m)).toarray()
    inv = np.argsort(perm)  # F is A[perm][:, perm] of the A that is solved with
    np.testing.assert_allclose(F[inv][:, inv] @ X, B, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize('n', [np.array([0.1, 0.5, -0.2]), np.array([0.05, 1.1, 0.1])])
def test_reynolds_jacobian_as_superlu_pivoted(n: np.ndarray) -> None:
    """Film and mixed film/contact Jacobians: the unpivoted factors solve as SuperLU's."""
    P = Parameters(n_theta=17, n_phi=19)
    g = make_grid(P.n_theta, P.n_phi)
    prob = StepProblem(
        P, g, np.zeros(g.shape), P.rho_0 * P.clearance * np.ones(g.shape), n, np.zeros(3), 1e-2
    )
    p = 1e6 * np.random.default_rng(0).random(g.shape) * g.interior
    st = prob.evaluate(p, n)
    if n[1] > 1.0:
        assert 0 < np.count_nonzero(~st.film[g.interior]) < g.n_unknowns
    values = jacobian_data(g, prob.R, prob.dt, st, p)
    m = g.n_unknowns
    A = sp.csc_matrix((values, (g.rows, g.cols)), shape=(m, m))
    b = np.random.default_rng(1).normal(size=m)
    fact = factorize(g, values)
    assert isinstance(fact.lu, sparse_lu.LU)
    x, x_ref = fact.solve(b), spla.splu(A).solve(b)
    assert np.max(np.abs(x - x_ref)) <= 1e-12 * np.max(np.abs(x_ref))


def test_refused_pivot_falls_back_to_pivoting() -> None:
    g = make_grid(7, 8)
    assert g.lu_fill is not None
    m = g.n_unknowns
    values = np.where(g.rows == g.cols, 4.0, -1.0)
    values[g.lu_perm[0]] = 0.0  # the first pivot (diagonal entries come first): regular, no LU
    assert not sparse_lu.factorize(g.lu_fill, values)[1]
    fact = factorize(g, values)
    assert isinstance(fact.lu, spla.SuperLU)
    A = sp.csc_matrix((values, (g.rows, g.cols)), shape=(m, m))
    b = np.arange(m, dtype=float)
    np.testing.assert_allclose(A @ fact.solve(b), b, atol=1e-9)


def test_singular_matrix_raises() -> None:
    g = make_grid(6, 6)
    with pytest.raises(RuntimeError, match='singular'):
        factorize(g, np.zeros(g.rows.size))


def test_large_grids_use_superlu() -> None:
    side = int(np.sqrt(sparse_lu.MAX_UNKNOWNS)) + 3
    g = make_grid(side, side)
    assert g.lu_fill is None
    values = np.where(g.rows == g.cols, 4.0, -1.0)
    assert isinstance(factorize(g, values).lu, spla.SuperLU)
