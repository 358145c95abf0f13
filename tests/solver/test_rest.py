"""Rest as a simulated state: the steps of a rest, and what a rest does to the next cycle."""

from __future__ import annotations

import numpy as np
import pytest

from solver import ParameterError, Parameters, Solver, annual_wear_rate
from solver.gait import cup_frame_inputs
from solver.gait.cycle import BODY_WEIGHT_SUBJECT01
from solver.rest import rest, rest_steps, standing_load


def test_rest_steps_grow_geometrically_and_end_at_the_duration() -> None:
    h = rest_steps(10.0, first_dt=0.01, growth=2.0)
    assert h.sum() == pytest.approx(10.0, rel=1e-12)
    assert np.allclose(h[1:-1] / h[:-2], 2.0) and h[-1] <= 2.0 * h[-2]
    assert rest_steps(0.0).size == 0
    with pytest.raises(ParameterError, match=r'rest duration = -1\.0: must be a finite number'):
        rest_steps(-1.0)
    with pytest.raises(ParameterError, match='need first_dt > 0, growth >= 1'):
        rest_steps(1.0, growth=0.5)


def test_the_standing_load_is_one_body_weight_upwards_in_the_hip_frame() -> None:
    P = Parameters()
    L = standing_load(P, BODY_WEIGHT_SUBJECT01)
    assert np.linalg.norm(L) == pytest.approx(BODY_WEIGHT_SUBJECT01)


P = Parameters(n_theta=17, n_phi=17)
N, W, DT = cup_frame_inputs(P)


def _cycle(s: Solver) -> float:
    dV = sum(s.step(load=N[k], omega=W[k], dt=DT).wear_volume_increment for k in range(70))
    return annual_wear_rate(dV)


@pytest.fixture(scope='module')
def walking() -> Solver:
    s = Solver(P)
    for _ in range(3):
        _cycle(s)
    return s


def test_a_rest_of_zero_length_is_continuous_walking(walking: Solver) -> None:
    a, b = Solver(P), Solver(P)
    a.restore(walking.state)
    b.restore(walking.state)
    assert rest(a, standing_load(P, BODY_WEIGHT_SUBJECT01), 0.0) == []
    assert _cycle(a) == _cycle(b)


def test_a_very_long_rest_drains_the_film_towards_the_dry_start(walking: Solver) -> None:
    s = Solver(P)
    s.restore(walking.state)
    L = standing_load(P, BODY_WEIGHT_SUBJECT01)
    results = rest(s, L, 1e8)
    assert all(float(np.linalg.norm(r.load - L)) <= P.tol_N * np.linalg.norm(L) for r in results)
    after_rest, from_rest = _cycle(s), _cycle(Solver(P))
    walked = Solver(P)
    walked.restore(walking.state)
    continuous = _cycle(walked)
    # the drained joint wears like the dry start, far more than continuous walking
    assert after_rest == pytest.approx(from_rest, rel=0.1)
    assert after_rest > 1.5 * continuous
