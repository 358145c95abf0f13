"""Sparse LU factorisation of the Reynolds Jacobian.

Setup once, factorise many: the 5-point pattern never changes, so the fill-reducing order
(minimum degree on ``A^T + A``; about half the fill of SuperLU's default COLAMD) and the
filled pattern of the factors are found once per grid (:func:`solver.grid.make_grid`), and
each Jacobian of up to ``sparse_lu.MAX_UNKNOWNS`` unknowns (the live grids) is factorised on
that pattern by :mod:`solver.sparse_lu`, without pivoting (in this order the gait's
Jacobians need none, although contact rows are 1e-4..1e-8 the size of film rows; measured
there). Larger Jacobians, and any whose pivot is refused (tiny or not finite), are
factorised by SuperLU with partial pivoting, in the same order (supernode relaxation and
panel size 1: the supernodes of a 2-D 5-point pattern are small); SuperLU also raises on an
exactly singular matrix.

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

from solver import sparse_lu
from solver.grid import Grid

Array = NDArray[np.float64]


class Factorization(NamedTuple):
    """A factorised Reynolds Jacobian together with the values it was made from."""

    values: Array
    """(nnz,) the matrix's values in the order of the grid's pattern (``Grid.rows``,
    ``Grid.cols``)."""
    lu: sparse_lu.LU | spla.SuperLU
    """LU of the matrix permuted by ``perm`` (rows and columns): on the grid's filled
    pattern, or SuperLU's where a pivot was refused."""
    perm: NDArray[np.int64]
    """``Grid.lu_perm``."""

    def solve(self, b: Array) -> Array:
        """``J^-1 b`` for b of shape (n,) or (n, k)."""
        if isinstance(self.lu, sparse_lu.LU):
            return self.lu.solve(b, self.perm)
        x = np.empty_like(b)
        x[self.perm] = self.lu.solve(b[self.perm])
        return x


def factorize(grid: Grid, values: Array) -> Factorization:
    """Sparse LU of the Jacobian with ``values`` on the grid's pattern (the same values give
    the same bits)."""
    if grid.lu_fill is not None:
        lu, ok = sparse_lu.factorize(grid.lu_fill, values)
        if ok:
            return Factorization(values, lu, grid.lu_perm)
    m = grid.n_unknowns
    A = sp.csc_matrix((values[grid.lu_order], grid.lu_indices, grid.lu_indptr), shape=(m, m))
    return Factorization(
        values, spla.splu(A, permc_spec='NATURAL', relax=1, panel_size=1), grid.lu_perm
    )
