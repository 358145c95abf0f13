"""The 1-D compliant slider with a contact plateau: the sphere's contact edge, resolved."""

from __future__ import annotations

import numpy as np
import pytest

from solver import ParameterError, Parameters
from solver.cavitation.plateau import Plateau, march

CASE = Plateau(Parameters(), e=1.2, U=1e-3)


def test_the_fluid_beside_the_plateau_converges_at_first_order_only_on_fine_grids() -> None:
    """0.4 s from the drained start: the contact carries the plateau, the fluid the band of
    micron gaps beside it; that share converges at first order from about 30 um a node, and
    a grid of 220 um a node (201 nodes over the arc) gets a tenth of it."""
    loads = {n: march(CASE, n, 0.01, 40) for n in (201, 1601, 3201, 6401)}
    fine = loads[6401]
    assert fine.contact > 10 * fine.fluid > 0
    d = [loads[a].fluid - loads[b].fluid for a, b in ((1601, 3201), (3201, 6401))]
    order = float(np.log2(d[0] / d[1]))
    assert 0.8 < order < 1.3
    limit = fine.fluid - d[1] / (2**order - 1)
    assert loads[201].fluid < 0.2 * limit
    assert 0.1 < fine.cavitated < 0.6


def test_the_harmonic_face_rule_converges_to_the_same_load_from_above() -> None:
    """The segment rule on the node film conducts far less across the edge than the face
    mean: on coarse grids it overshoots the fluid's load (the mean undershoots), and both
    meet on the fine grid: two discretisations of one equation."""
    case = Plateau(Parameters(), e=1.2, U=1e-3, faces='harmonic')
    coarse, fine = march(case, 201, 0.01, 40), march(case, 6401, 0.01, 40)
    mean_coarse, mean_fine = march(CASE, 201, 0.01, 40), march(CASE, 6401, 0.01, 40)
    assert fine.fluid == pytest.approx(mean_fine.fluid, rel=0.03)
    assert coarse.fluid > 1.5 * fine.fluid > 10 * mean_coarse.fluid


def test_a_bad_case_is_refused_by_name() -> None:
    with pytest.raises(ParameterError, match='plateau case'):
        Plateau(Parameters(), U=0.0)
    with pytest.raises(ParameterError, match='plateau march'):
        march(CASE, 3, 0.01, 1)
    with pytest.raises(ParameterError, match="'mean' or 'harmonic'"):
        Plateau(Parameters(), faces='upwind')  # type: ignore[arg-type]
