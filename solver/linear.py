"""Sparse factorisation of the Reynolds Jacobian.

The 5-point pattern is structurally symmetric, so columns are ordered by minimum degree on
``A^T + A``: about half the fill and 1.5x faster than SuperLU's default COLAMD at 100 x 100.
Partial pivoting stays on: contact rows are 1e-4..1e-8 the size of film rows.

Measured and not adopted (bench notes in the README): GMRES preconditioned with the step's
first factorisation (successive Newton Jacobians differ too much where the contact set
moves: 80 % of the solves needed a fresh factorisation anyway), and MKL PARDISO through
pypardiso (1.6x on refactorisation for a 1.2 GB dependency).
"""

from __future__ import annotations

import scipy.sparse as sp
import scipy.sparse.linalg as spla


def factorize(J: sp.csc_matrix) -> spla.SuperLU:
    """Sparse LU of a Reynolds Jacobian (CSC)."""
    return spla.splu(J, permc_spec='MMD_AT_PLUS_A')
