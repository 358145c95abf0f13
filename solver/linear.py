"""Sparse LU factorisation of the Reynolds Jacobian.

Setup once, factorise many: the 5-point pattern never changes, so the fill-reducing order
(minimum degree on ``A^T + A``; about half the fill of SuperLU's default COLAMD) is found
once per grid (:func:`solver.grid.make_grid`), and each Jacobian is assembled straight into
the symmetrically permuted CSC pattern and factorised in that order. SuperLU's supernode
relaxation and panel size are set to 1: the supernodes of a 2-D 5-point pattern are small,
and the defaults (10 and 20) cost time on them. Together 1.6x faster than ordering each
matrix anew with the defaults (17.5 vs 27.6 ms median at 100 x 100, the same fill).
Partial pivoting stays on: contact rows are 1e-4..1e-8 the size of film rows.

Measured and not adopted (docs/solver-studies.md): GMRES preconditioned with an earlier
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
    """(nnz,) the matrix's values in the order of the grid's pattern (``Grid.rows``,
    ``Grid.cols``)."""
    lu: spla.SuperLU
    """LU of the matrix permuted by ``perm`` (rows and columns)."""
    perm: NDArray[np.int64]
    """``Grid.lu_perm``."""

    def solve(self, b: Array) -> Array:
        """``J^-1 b`` for b of shape (n,) or (n, k)."""
        x = np.empty_like(b)
        x[self.perm] = self.lu.solve(b[self.perm])
        return x


def factorize(grid: Grid, values: Array) -> Factorization:
    """Sparse LU of the Jacobian with ``values`` on the grid's pattern (the same values give
    the same bits)."""
    m = grid.n_unknowns
    A = sp.csc_matrix((values[grid.lu_order], grid.lu_indices, grid.lu_indptr), shape=(m, m))
    lu = spla.splu(A, permc_spec='NATURAL', relax=1, panel_size=1)
    return Factorization(values, lu, grid.lu_perm)
