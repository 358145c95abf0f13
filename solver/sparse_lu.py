"""Sparse LU on a fixed symmetric pattern: the symbolic factorisation once, the numeric many.

The Reynolds Jacobian keeps one 5-point pattern for the life of a grid, and in the
fill-reducing order of :mod:`solver.grid` it factorises stably without pivoting: on 407
Jacobians of three gait cycles from rest (41 x 41 graded 2, contact rows 1e-4..1e-8 the size
of film rows) the unpivoted factors solve to within 3e-15 (relative) of SuperLU's partially
pivoted ones (which do swap rows in some of them). So the fill is that of the
structure alone, and it is found once (:func:`symbolic`: the elimination tree and the row
patterns of ``L``, as for a Cholesky factor of the symmetric pattern); each Jacobian is then
factorised in place on that pattern (:func:`factorize`, row by row, the ``ikj`` order) with
no search, allocation or pivoting. A pivot that is not finite or is below :data:`PIVOT_TOL`
of its row's largest entry is reported (``ok`` False), and the caller factorises with
pivoting instead.

Arrays are CSR of the filled pattern ``F = L + U`` (both triangles, sorted columns): ``L`` is
unit lower triangular and stored below the diagonal, ``U`` on and above it.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Index = NDArray[np.int64]
Unsigned = NDArray[np.uint32]
"""Index arrays of the compiled loops: unsigned, so that an index needs no test for a
negative (wrap-around) value (about a quarter off the elimination at 41 x 41 against
int64), and 32 bits wide, half the index traffic of 64 (a further fifth off; the factors
of the largest static system hold about 1e5 entries)."""

MAX_UNKNOWNS = 3600
"""Largest system factorised on the static pattern (60 x 60 interior nodes, about 1e5
entries in the factors, 0.8 MB). Above it SuperLU's supernodal kernels are faster: measured
0.39 / 0.89, 1.07 / 1.74, 3.3 / 4.3, 5.9 / 6.5, 14.7 / 14.7, 10.1 / 9.2 and 139 / 66 ms
(static / SuperLU) at 29, 39, 49, 59, 69, 79 and 159 interior nodes a side."""
PIVOT_TOL = 1e-13
"""Smallest accepted ``|u_ii| / max_j |a_ij|``; below it the factorisation is refused."""


class Pattern(NamedTuple):
    """The filled pattern of ``L + U`` in CSR, and where the matrix's own entries sit in it."""

    indptr: Unsigned
    """(m + 1,) row pointers."""
    indices: Unsigned
    """(nnz,) column indices, sorted within each row."""
    diag: Unsigned
    """(m,) position of each row's diagonal entry."""
    slots: Index
    """Position in the filled pattern of each entry of the matrix, in the order of the
    ``rows``, ``cols`` given to :func:`symbolic`."""


class LU(NamedTuple):
    """A numeric factorisation on a :class:`Pattern`."""

    pattern: Pattern
    values: Array
    """(nnz,) ``L`` (strictly lower part) and ``U`` (the rest)."""

    def solve(self, b: Array, perm: Index | None = None) -> Array:
        """``A^-1 b`` for ``b`` of shape (m,) or (m, k).

        With ``perm`` (m,), the factorised matrix is ``A[perm][:, perm]`` of a matrix ``A``
        in another order, and the solve is with that ``A``: ``x[perm] = LU^-1 b[perm]``.
        """
        B = np.asarray(b, dtype=float)
        x = np.empty_like(B)
        order: Unsigned = (np.arange(B.shape[0]) if perm is None else perm).astype(np.uint32)
        p = self.pattern
        _substitute(
            p.indptr,
            p.indices,
            p.diag,
            self.values,
            order,
            B.reshape(B.shape[0], -1),
            x.reshape(B.shape[0], -1),
        )
        return x


def symbolic(rows: Index, cols: Index, m: int) -> Pattern:
    """The filled pattern of the LU of an ``m x m`` matrix with entries at (rows, cols).

    The pattern must be structurally symmetric with a full diagonal (the 5-point stencil is);
    ``L`` then has the pattern of the Cholesky factor of the pattern, found from the
    elimination tree.
    """
    rows = np.asarray(rows, dtype=np.int64)
    cols = np.asarray(cols, dtype=np.int64)
    order = np.lexsort((cols, rows))
    a_ptr = np.zeros(m + 1, dtype=np.int64)
    np.add.at(a_ptr, rows + 1, 1)
    a_ptr = np.cumsum(a_ptr)
    a_idx = cols[order]
    parent = _etree(a_ptr, a_idx, m)
    counts = _row_counts(a_ptr, a_idx, parent)
    l_ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    l_idx = np.empty(l_ptr[-1], dtype=np.int64)
    _row_patterns(a_ptr, a_idx, parent, l_ptr, l_idx)
    # U = L^T structurally: the upper part of row i is the rows of L's column i
    upper_rows = np.repeat(np.arange(m, dtype=np.int64), counts)
    low = np.stack([np.repeat(np.arange(m), counts), l_idx])
    up = np.stack([l_idx, upper_rows])
    diag = np.stack([np.arange(m), np.arange(m)])
    r, c = np.concatenate([low, diag, up], axis=1)
    key = np.lexsort((c, r))
    r, c = r[key], c[key]
    indptr = np.zeros(m + 1, dtype=np.int64)
    np.add.at(indptr, r + 1, 1)
    indptr = np.cumsum(indptr)
    indices = c.astype(np.int64)
    diag_pos = np.flatnonzero(r == c).astype(np.int64)
    slots = np.searchsorted(r * m + c, rows * m + cols).astype(np.int64)
    u = np.uint32
    return Pattern(indptr.astype(u), indices.astype(u), diag_pos.astype(u), slots)


def factorize(pattern: Pattern, a: Array) -> tuple[LU, bool]:
    """Numeric LU of the matrix with entries ``a`` (in :attr:`Pattern.slots` order).

    Returns the factors and whether every pivot was accepted; when not, the factors are
    incomplete and must not be used.
    """
    values = np.zeros(pattern.indices.size)
    values[pattern.slots] = a
    work = np.zeros(pattern.diag.size)
    ok = _eliminate(pattern.indptr, pattern.indices, pattern.diag, values, work, PIVOT_TOL)
    return LU(pattern, values), bool(ok)


@numba.njit(cache=True)
def _etree(a_ptr: Index, a_idx: Index, m: int) -> Index:  # pragma: no cover - compiled
    """Elimination tree of a symmetric pattern (Liu's algorithm with path compression)."""
    parent = np.full(m, -1, dtype=np.int64)
    ancestor = np.full(m, -1, dtype=np.int64)
    for k in range(m):
        for p in range(a_ptr[k], a_ptr[k + 1]):
            i = a_idx[p]
            while i != -1 and i < k:
                nxt = ancestor[i]
                ancestor[i] = k
                if nxt == -1:
                    parent[i] = k
                i = nxt
    return parent


@numba.njit(cache=True)
def _row_counts(a_ptr: Index, a_idx: Index, parent: Index) -> Index:  # pragma: no cover
    """Entries of each row of ``L`` below the diagonal, from the elimination tree."""
    m = parent.size
    mark = np.full(m, -1, dtype=np.int64)
    counts = np.zeros(m, dtype=np.int64)
    for k in range(m):
        mark[k] = k
        for p in range(a_ptr[k], a_ptr[k + 1]):
            i = a_idx[p]
            while i < k and mark[i] != k:
                mark[i] = k
                counts[k] += 1
                i = parent[i]
    return counts


@numba.njit(cache=True)
def _row_patterns(
    a_ptr: Index, a_idx: Index, parent: Index, l_ptr: Index, l_idx: Index
) -> None:  # pragma: no cover - compiled
    """Fill ``l_idx`` with the sorted column indices of each row of ``L``, from the
    elimination tree."""
    m = parent.size
    mark = np.full(m, -1, dtype=np.int64)
    for k in range(m):
        mark[k] = k
        top = l_ptr[k]
        for p in range(a_ptr[k], a_ptr[k + 1]):
            i = a_idx[p]
            while i < k and mark[i] != k:
                mark[i] = k
                l_idx[top] = i
                top += 1
                i = parent[i]
        l_idx[l_ptr[k] : l_ptr[k + 1]] = np.sort(l_idx[l_ptr[k] : l_ptr[k + 1]])


@numba.njit(cache=True)
def _eliminate(
    indptr: Unsigned, indices: Unsigned, diag: Unsigned, v: Array, w: Array, tol: float
) -> bool:  # pragma: no cover - compiled
    """In-place ``ikj`` elimination on the filled pattern; False at a refused pivot."""
    m = diag.size
    for i in range(m):
        a, b = indptr[i], indptr[i + 1]
        big = 0.0
        for p in range(a, b):
            w[indices[p]] = v[p]
            big = max(big, abs(v[p]))
        for p in range(a, diag[i]):
            k = indices[p]
            lik = w[k] / v[diag[k]]
            w[k] = lik
            for q in range(diag[k] + 1, indptr[k + 1]):
                w[indices[q]] -= lik * v[q]
        piv = w[i]
        if not (abs(piv) > tol * big) or not np.isfinite(piv):
            return False
        for p in range(a, b):
            v[p] = w[indices[p]]
    return True


@numba.njit(cache=True)
def _substitute(
    indptr: Unsigned,
    indices: Unsigned,
    diag: Unsigned,
    v: Array,
    perm: Unsigned,
    B: Array,
    out: Array,
) -> None:  # pragma: no cover - compiled
    """``out[perm] = U^-1 L^-1 B[perm]`` for ``B`` and ``out`` (m, k): four columns at a
    time in registers (one pass over the factors for the four), the rest one by one; each
    entry's sum in the same order either way."""
    m, k = B.shape
    X = np.empty((m, k))
    for i in range(m):
        for c in range(k):
            X[i, c] = B[perm[i], c]
    c = 0
    while c + 4 <= k:
        _substitute4(indptr, indices, diag, v, X, c)
        c += 4
    while c < k:
        _substitute1(indptr, indices, diag, v, X, c)
        c += 1
    for i in range(m):
        for c in range(k):
            out[perm[i], c] = X[i, c]


@numba.njit(cache=True)
def _substitute1(
    indptr: Unsigned, indices: Unsigned, diag: Unsigned, v: Array, X: Array, c: int
) -> None:  # pragma: no cover - compiled
    """Forward and back substitution of the column ``c`` of ``X`` (m, k), in place."""
    m = X.shape[0]
    for i in range(m):
        s = X[i, c]
        for p in range(indptr[i], diag[i]):
            s -= v[p] * X[indices[p], c]
        X[i, c] = s
    for i in range(m - 1, -1, -1):
        s = X[i, c]
        for p in range(diag[i] + 1, indptr[i + 1]):
            s -= v[p] * X[indices[p], c]
        X[i, c] = s / v[diag[i]]


@numba.njit(cache=True)
def _substitute4(
    indptr: Unsigned, indices: Unsigned, diag: Unsigned, v: Array, X: Array, c: int
) -> None:  # pragma: no cover - compiled
    """Forward and back substitution of the columns ``c`` to ``c + 3`` of ``X`` (m, k), in
    place."""
    m = X.shape[0]
    for i in range(m):
        s0, s1, s2, s3 = X[i, c], X[i, c + 1], X[i, c + 2], X[i, c + 3]
        for p in range(indptr[i], diag[i]):
            j, a = indices[p], v[p]
            s0 -= a * X[j, c]
            s1 -= a * X[j, c + 1]
            s2 -= a * X[j, c + 2]
            s3 -= a * X[j, c + 3]
        X[i, c], X[i, c + 1], X[i, c + 2], X[i, c + 3] = s0, s1, s2, s3
    for i in range(m - 1, -1, -1):
        s0, s1, s2, s3 = X[i, c], X[i, c + 1], X[i, c + 2], X[i, c + 3]
        for p in range(diag[i] + 1, indptr[i + 1]):
            j, a = indices[p], v[p]
            s0 -= a * X[j, c]
            s1 -= a * X[j, c + 1]
            s2 -= a * X[j, c + 2]
            s3 -= a * X[j, c + 3]
        d = v[diag[i]]
        X[i, c], X[i, c + 1], X[i, c + 2], X[i, c + 3] = s0 / d, s1 / d, s2 / d, s3 / d
