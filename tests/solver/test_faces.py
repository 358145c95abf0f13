"""The segment rule: the 1-D flux integrated along a segment whose gap crosses Delta_b."""

from __future__ import annotations

import numpy as np
import pytest

from solver.faces import segment

DB = 30e-9


def _quadrature(a: float, b: float) -> tuple[float, float]:
    """``G``, ``H`` by the trapezoidal rule on 400001 points of ``max(Db, h0)``."""
    s = np.linspace(0.0, 1.0, 400_001)
    h = np.maximum(DB, a + (b - a) * s)
    I3, I2 = np.trapezoid(h**-3.0, s), np.trapezoid(h**-2.0, s)
    return float(1.0 / I3), float(I2 / I3)


@pytest.mark.parametrize(
    ('a', 'b'),
    [(2e-6, 5e-7), (1e-6, 1e-6), (-4e-7, 3e-6), (3e-6, 10e-9), (-1e-6, 10e-9), (DB, 2e-6)],
)
def test_the_face_gaps_are_the_integrals_of_the_clipped_linear_gap(a: float, b: float) -> None:
    sg = segment(np.array([a]), np.array([b]), DB)
    G, H = _quadrature(a, b)
    assert sg.G[0] == pytest.approx(G, rel=1e-6)
    assert sg.H[0] == pytest.approx(H, rel=1e-6)
    assert DB <= sg.H[0] <= max(a, b, DB)


def test_the_derivatives_are_those_of_the_integrals() -> None:
    rng = np.random.default_rng(3)
    a, b = rng.uniform(-1e-6, 3e-6, 500), rng.uniform(-1e-6, 3e-6, 500)
    sg = segment(a, b, DB)
    for k in (0, 1):
        da = 1e-13 * np.ones(500) if k == 0 else np.zeros(500)
        db = 1e-13 * np.ones(500) if k == 1 else np.zeros(500)
        up, dn = segment(a + da, b + db, DB), segment(a - da, b - db, DB)
        for name, fd, exact in (
            ('G', (up.G - dn.G) / 2e-13, sg.dG[k]),
            ('H', (up.H - dn.H) / 2e-13, sg.dH[k]),
        ):
            scale = np.abs(getattr(sg, name)) / np.maximum(np.abs(a if k == 0 else b), DB)
            assert np.max(np.abs(fd - exact) / (np.abs(fd) + scale)) < 1e-5, name


def test_on_a_smooth_film_the_rule_is_the_face_mean_to_second_order() -> None:
    """Two open nodes ``h (1 -+ eps)``: the gaps over the face means differ from 1 by
    ``O(eps^2)``."""
    eps = np.array([0.1, 0.05, 0.025])
    a, b = 1e-6 * (1.0 - eps), 1e-6 * (1.0 + eps)
    sg = segment(a, b, DB)
    for dev in (1.0 - sg.G / (0.5 * (a**3 + b**3)), 1.0 - sg.H / (0.5 * (a + b))):
        order = np.log2(dev[:-1] / dev[1:])
        assert np.all(np.abs(order - 2.0) < 0.05)


def test_across_the_edge_the_face_conducts_as_its_thin_part() -> None:
    """Half the segment in contact: the mean of h^3 is the open node's half, the rule
    about Delta_b^3 / (its share): two thousand times less for a 1.2 um open node."""
    sg = segment(np.array([-1.2e-6]), np.array([1.2e-6]), DB)
    assert sg.G[0] / (0.5 * (DB**3 + 1.2e-6**3)) < 1e-3
    assert 1.0 < sg.G[0] / DB**3 < 2.5
