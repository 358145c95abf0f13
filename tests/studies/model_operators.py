"""Model operators for the relaxation and multigrid studies' tests."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


def grid_operator(m: int, east: float, west: float) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray]:
    """5-point operator on an m x m block, row-major: centre -4, theta neighbours ``west``
    (i-1) and ``east`` (i+1), phi neighbours 1."""
    T = sp.diags([west * np.ones(m - 1), np.zeros(m), east * np.ones(m - 1)], [-1, 0, 1])
    S = sp.diags([np.ones(m - 1), np.zeros(m), np.ones(m - 1)], [-1, 0, 1])
    I = sp.identity(m)
    A = sp.kron(T, I) + sp.kron(I, S) - 4.0 * sp.identity(m * m)
    i, j = np.meshgrid(np.arange(m), np.arange(m), indexing='ij')
    return sp.csr_matrix(A), i.ravel(), j.ravel()
