"""The settings and error measures of ``bench.precision``."""

from __future__ import annotations

import numpy as np
import pytest

from bench.precision import Cycle, Setting, errors


def test_settings_parse_and_name_themselves() -> None:
    s = Setting.parse('41g3s4')
    assert s == Setting(41, 3.0, 4, 'coupled') and s.name == '41g3s4'
    assert Setting.parse('100r') == Setting(100, 1.0, 1, 'reference')
    P = Setting.parse('31g2.5s2').parameters()
    assert (P.n_theta, P.grid_grading, P.substeps) == (31, 2.5, 2)
    adaptive = Setting.parse('41t0.02')
    assert adaptive.parameters().substep_tol == 0.02 and adaptive.name == '41t0.02'
    assert 'adaptive' in adaptive.family
    bdf2 = Setting.parse('41g2s2bT')
    assert bdf2.name == '41g2s2bT' and 'BDF2' in bdf2.family
    assert bdf2.parameters().time_scheme == 'bdf2' and bdf2.parameters().tol_N == 1e-4
    default = Setting.parse('41g2s2n0.001c')
    assert default.name == '41g2s2n0.001c' and 'cycle predictor' in default.family
    P = default.parameters()
    assert (P.predictor, P.tol_N, P.substeps, P.grid_grading) == ('cycle', 1e-3, 2, 2.0)
    expected = r"setting '41x41': expected N\[gR\]\[sK\]\[tTOL\]\[nTOL\]\[b\]\[c\]"
    with pytest.raises(SystemExit, match=expected):
        Setting.parse('41x41')


def test_errors_are_the_largest_relative_errors_over_the_cycle() -> None:
    rng = np.random.default_rng(3)
    n = rng.normal(size=(70, 3)) + np.array([0.0, 1.2, 0.0])
    p, h = 1e7 * (1 + rng.random(70)), 3e-8 * (1 + rng.random(70))
    ref = {'n': n, 'p_max': p, 'h_min': h, 'wear': 20.0}
    same = errors(Cycle(n, p, h, 20.0, np.zeros(70)), ref)
    assert all(v == 0.0 for v in same.values())
    p2 = p.copy()
    p2[17] *= 1.03
    n2 = n.copy()
    n2[5] *= 0.99
    e = errors(Cycle(n2, p2, h, 21.0, np.zeros(70)), ref)
    assert e['p_max'] == pytest.approx(0.03) and e['n'] == pytest.approx(0.01)
    assert e['wear'] == pytest.approx(0.05) and e['h_min'] == 0.0


def test_a_cycle_keeps_its_updates_through_the_record() -> None:
    from bench.precision import _cycle_from_json, _cycle_json

    rng = np.random.default_rng(5)
    c = Cycle(rng.random((70, 3)), rng.random(70), rng.random(70), 2.8, rng.random(70))
    c = c._replace(updates=rng.integers(1, 9, 70).astype(float))
    back = _cycle_from_json(_cycle_json(c))
    assert np.array_equal(back.updates, c.updates) and np.array_equal(back.seconds, c.seconds)
    older = _cycle_json(c)
    del older['updates']  # a record from before the updates were kept
    assert _cycle_from_json(older).updates.size == 0
