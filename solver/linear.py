"""Sparse factorisation of the Reynolds Jacobian.

The 5-point pattern is structurally symmetric, so columns are ordered by minimum degree on
``A^T + A``: about half the fill and 1.5x faster than SuperLU's default COLAMD at 100 x 100.
Partial pivoting stays on: contact rows are 1e-4..1e-8 the size of film rows.

Measured and not adopted (bench notes in the README): GMRES preconditioned with an earlier
factorisation (successive Newton Jacobians differ too much where the pressure builds up),
MKL PARDISO through pypardiso (1.6x on refactorisation for a 1.2 GB dependency), UMFPACK
through cvxopt (numeric factorisation as slow as SuperLU's here) and algebraic multigrid
(pyamg: 5-10x slower than the factorisation per solve).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from solver.grid import Grid

Array = NDArray[np.float64]


class Factorization(NamedTuple):
    """A factorised Reynolds Jacobian together with the values it was made from."""

    values: Array
    """(nnz,) the matrix's values on the grid's fixed pattern, CSC order."""
    lu: spla.SuperLU


def factorize(J: sp.csc_matrix) -> spla.SuperLU:
    """Sparse LU of a Reynolds Jacobian (CSC)."""
    return spla.splu(J, permc_spec='MMD_AT_PLUS_A')


def factorization(J: sp.csc_matrix) -> Factorization:
    """:func:`factorize`, keeping the values (a Jacobian on the grid's pattern)."""
    return Factorization(J.data.copy(), factorize(J))


def refactorize(grid: Grid, values: Array) -> Factorization:
    """The factorisation of :func:`factorization` again from its ``values`` alone (the same
    matrix, so the same bits)."""
    m = grid.n_unknowns
    J = sp.csc_matrix((values, grid.csc_indices, grid.csc_indptr), shape=(m, m))
    return Factorization(values, factorize(J))
