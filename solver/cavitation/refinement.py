"""Local refinement of a 1-D grid about moving points, with a conservative remap.

The nodes of a vertex-centred finite-volume grid (control volumes half way to each
neighbour, as :mod:`solver.cavitation.plateau` and the sphere have them) made by splitting
the cells of an even coarse grid in halves, level by level, where they lie within ``reach``
cells of their level of a point (the edge of a contact), so that the spacing falls by a
factor of two a level towards each point and is the coarse one far from them: the 1-D form of
a quadtree refined along a curve. :func:`remap` carries a density (a film content, kg/m^2
or m) from one grid's control volumes to another's by the overlap of the two, so that a
grid made again about points that have moved keeps the integral to round-off.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from solver.errors import ParameterError

Array = NDArray[np.float64]


def dyadic(length: float, coarse: int, levels: int, points: Array, reach: int = 4) -> Array:
    """Nodes over ``[0, length]``: ``coarse`` even nodes, and ``levels`` times the cells
    within ``reach`` cells of their own size from any of ``points`` split in halves.

    Parameters
    ----------
    length : float
        m.
    coarse : int
        Nodes of the coarse grid (>= 3).
    levels : int
        Levels of refinement (>= 0): the finest spacing is the coarse one over ``2**levels``.
    points : (k,) array
        Where to refine, m (a point outside ``[0, length]`` refines the cells within reach
        of it, if any).
    reach : int
        Cells of each level kept on either side of a point (>= 2: with one, a point on a
        node leaves the balance of neighbouring levels to round-off).

    Returns
    -------
    (n,) array
        Ascending nodes, ``0`` and ``length`` included.
    """
    if coarse < 3 or levels < 0 or reach < 2 or not length > 0:
        msg = (
            f'dyadic grid: length = {length!r}, coarse = {coarse}, levels = {levels}, '
            f'reach = {reach}: need length > 0, coarse >= 3, levels >= 0, reach >= 2'
        )
        raise ParameterError(msg)
    at = np.asarray(points, dtype=float).ravel()
    if not np.all(np.isfinite(at)):
        msg = f'dyadic grid: the points {at} must be finite'
        raise ParameterError(msg)
    x = np.linspace(0.0, length, coarse)
    H = length / (coarse - 1)
    for level in range(levels if at.size else 0):  # no points: nowhere to refine
        size = H / 2**level
        lo, hi = x[:-1], x[1:]
        # the distance from each cell to the nearest point (0 inside the cell)
        gap = np.maximum(lo[:, None] - at[None, :], at[None, :] - hi[:, None])
        near = np.min(np.maximum(gap, 0.0), axis=1) < reach * size
        split = near & (hi - lo > 0.75 * size)  # cells of this level only
        x = np.sort(np.concatenate([x, 0.5 * (lo[split] + hi[split])]))
    return np.asarray(x, dtype=np.float64)


def control_bounds(x: Array) -> Array:
    """The control volumes' bounds of the nodes ``x`` (n,): (n + 1,) m, half way between
    neighbours and the ends at the first and last node."""
    return np.concatenate([[x[0]], 0.5 * (x[1:] + x[:-1]), [x[-1]]])


def remap(x_old: Array, c_old: Array, x_new: Array) -> Array:
    """A density ``c_old`` (n_old,), constant over each control volume of the nodes
    ``x_old``, averaged over the control volumes of ``x_new`` (the same ends, exactly):
    (n_new,). ``sum(w_new c_new) == sum(w_old c_old)`` to round-off, ``w`` the volumes'
    widths: each new volume sums the pieces of the old ones it overlaps (no differences of
    running sums, so a film of nanometres beside one of microns keeps its digits), and the
    same nodes return the density unchanged."""
    x_old, x_new = np.asarray(x_old, dtype=float), np.asarray(x_new, dtype=float)
    if len(c_old) != len(x_old):
        msg = f'remap: {len(c_old)} values for {len(x_old)} nodes'
        raise ParameterError(msg)
    b_old, b_new = control_bounds(x_old), control_bounds(x_new)
    if b_old[0] != b_new[0] or b_old[-1] != b_new[-1]:
        msg = (
            f'remap: the grids span [{b_old[0]}, {b_old[-1]}] and [{b_new[0]}, {b_new[-1]}], '
            'not the same interval'
        )
        raise ParameterError(msg)
    if b_old.size == b_new.size and np.array_equal(b_old, b_new):
        return np.array(c_old, dtype=np.float64)  # the same volumes: nothing to move
    # the pieces between the two grids' bounds, each inside one old and one new volume
    cuts = np.union1d(b_old, b_new)
    cuts = cuts[(cuts >= b_new[0]) & (cuts <= b_new[-1])]
    middle = 0.5 * (cuts[1:] + cuts[:-1])
    old = np.clip(np.searchsorted(b_old, middle) - 1, 0, len(c_old) - 1)
    new = np.clip(np.searchsorted(b_new, middle) - 1, 0, len(x_new) - 1)
    amount = np.zeros(len(x_new))
    np.add.at(amount, new, np.diff(cuts) * np.asarray(c_old)[old])
    return np.asarray(amount / np.diff(b_new), dtype=np.float64)
