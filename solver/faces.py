"""Face coefficients of a film whose gap is resolved inside the cell: the segment rule.

The Reynolds rows take the flux through the face between two nodes as the face mean of the
node coefficients: ``h^3`` for Poiseuille, ``h`` for Couette. Where the film leaves the
contact the gap goes from ``Delta_b`` to microns between two nodes, and the mean of ``h^3``
is the larger node's: the face conducts as if the whole segment had the open gap, and the
pressure the fluid builds beside the contact leaks away (the 1-D contact-plateau case,
:mod:`solver.cavitation.plateau`, measures a tenth of the converged fluid load so).

The segment rule integrates the 1-D flux exactly along the segment instead, with the
undeformed-by-contact gap ``h0`` linear between the nodes and the film
``h = max(Delta_b, h0)`` (the switch of (9), which puts a kink inside the cell the contact
edge crosses). A steady flux ``q = -h^3 / (12 mu) p' + U h / 2`` through the segment of length
``L`` with constant ``mu`` and ``U`` gives::

    q = -G / (12 mu) (p_hi - p_lo) / L + U H / 2,
    G = 1 / int_0^1 h^-3 ds,    H = int_0^1 h^-2 ds / int_0^1 h^-3 ds,

so ``G`` is the face's conductance gap cubed and ``H`` its Couette gap. For two open nodes
``G = 2 a^2 b^2 / (a + b)`` and ``H = 2 a b / (a + b)`` (the harmonic mean), which equal the
face means to second order in ``b - a``: a discretisation of the same equation, converging
to the same limit. :func:`segment` gives them with their derivatives in the two nodes'
``h0``. Given the node
film ``h`` instead of ``h0`` (no node below ``Delta_b``), the rule is the harmonic means.
docs/physics.md measures both on the plateau case.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


class Segment(NamedTuple):
    """The segment rule's face gaps and their derivatives in the end nodes' ``h0``; each
    of the shape of the node pairs."""

    G: Array
    """Conductance gap cubed, ``1 / int h^-3``, m^3."""
    H: Array
    """Couette gap, ``int h^-2 / int h^-3``, m."""
    dG: tuple[Array, Array]
    """``dG / d h0`` at the first and at the second node, m^2."""
    dH: tuple[Array, Array]
    """``dH / d h0`` at the first and at the second node (-)."""


def _integrals(lo: Array, hi: Array, Db: float) -> tuple[Array, Array, Array, Array, Array, Array]:
    """``I3 = int h^-3``, ``I2 = int h^-2`` over a segment from ``lo`` to ``hi`` (``lo <=
    hi``, both ``h0``) and their derivatives in ``lo`` and ``hi``."""
    a = np.maximum(lo, Db)  # an open end, or the edge where h0 reaches Delta_b
    b = np.maximum(hi, Db)
    # the open part, linear from a to b: int h^-3 = (a + b) / (2 a^2 b^2), int h^-2 = 1/(a b)
    J3 = (a + b) / (2.0 * a * a * b * b)
    J2 = 1.0 / (a * b)
    dJ3_da = -1.0 / (2.0 * a * a * b * b) - 1.0 / (a**3 * b)
    dJ3_db = -1.0 / (2.0 * a * a * b * b) - 1.0 / (a * b**3)
    dJ2_da, dJ2_db = -1.0 / (a * a * b), -1.0 / (a * b * b)
    # the share s of the segment in contact (h0 below Delta_b), at the low end
    crossing = (lo < Db) & (hi > Db)
    span = np.where(crossing, hi - lo, 1.0)
    s = np.where(crossing, (Db - lo) / span, np.where(hi <= Db, 1.0, 0.0))
    ds_dlo = np.where(crossing, (Db - hi) / span**2, 0.0)
    ds_dhi = np.where(crossing, -(Db - lo) / span**2, 0.0)
    A3, A2 = Db**-3, Db**-2
    I3 = s * A3 + (1.0 - s) * J3
    I2 = s * A2 + (1.0 - s) * J2
    open_lo = lo >= Db  # a depends on lo where lo is open (at Delta_b: the limit from above,
    # which the one from below equals: I3 and I2 are C1 there)
    dI3_lo = ds_dlo * (A3 - J3) + (1.0 - s) * np.where(open_lo, dJ3_da, 0.0)
    dI2_lo = ds_dlo * (A2 - J2) + (1.0 - s) * np.where(open_lo, dJ2_da, 0.0)
    open_hi = hi > Db
    dI3_hi = ds_dhi * (A3 - J3) + (1.0 - s) * np.where(open_hi, dJ3_db, 0.0)
    dI2_hi = ds_dhi * (A2 - J2) + (1.0 - s) * np.where(open_hi, dJ2_db, 0.0)
    return I3, I2, dI3_lo, dI3_hi, dI2_lo, dI2_hi


def segment(h0_1: Array, h0_2: Array, Db: float) -> Segment:
    """The segment rule between nodes with ``h0`` (m) ``h0_1`` and ``h0_2`` (arrays of one
    shape) and the boundary layer ``Db`` (m)."""
    h0_1 = np.asarray(h0_1, dtype=np.float64)
    h0_2 = np.asarray(h0_2, dtype=np.float64)
    swap = h0_1 > h0_2
    lo, hi = np.where(swap, h0_2, h0_1), np.where(swap, h0_1, h0_2)
    I3, I2, d3_lo, d3_hi, d2_lo, d2_hi = _integrals(lo, hi, Db)
    G, H = 1.0 / I3, I2 / I3
    dG_lo, dG_hi = -d3_lo * G * G, -d3_hi * G * G
    dH_lo, dH_hi = (d2_lo - H * d3_lo) / I3, (d2_hi - H * d3_hi) / I3
    return Segment(
        G,
        H,
        (np.where(swap, dG_hi, dG_lo), np.where(swap, dG_lo, dG_hi)),
        (np.where(swap, dH_hi, dH_lo), np.where(swap, dH_lo, dH_hi)),
    )
