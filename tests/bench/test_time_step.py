"""The time-step study of ``bench.time_step``: backward Euler converges at first order."""

from __future__ import annotations

import pytest

from bench.time_step import Run, differences, run


@pytest.fixture(scope='module')
def runs() -> list[Run]:
    # the second cycle from the separated start on 21 x 21 nodes, past the start-up squeeze
    return [run(21, k, warm_cycles=1) for k in (35, 70, 140)]


def test_the_eccentricity_converges_at_first_order_in_dt(runs: list[Run]) -> None:
    coarse, medium, fine = runs
    d_coarse = differences(coarse, medium)[0]  # mean |n_35 - n_70| / |n|
    d_fine = differences(medium, fine)[0]
    # halving dt halves the difference for a first-order scheme; 4 would be second order,
    # 1 no convergence (measured 1.8)
    assert 1.5 < d_coarse / d_fine < 2.6
    assert d_fine < 1e-2


def test_the_mixed_regime_wears_both_in_contact_and_in_the_open_film(runs: list[Run]) -> None:
    for r in runs:
        assert 0.0 < r.film_wear < r.last_cycle_wear
        assert r.eccentricity.shape == (r.samples_per_cycle, 3)


def test_rates_without_common_sample_times_are_refused(runs: list[Run]) -> None:
    coarse = runs[0]
    with pytest.raises(ValueError, match='50 samples per cycle are not a multiple of 35'):
        differences(coarse, coarse._replace(samples_per_cycle=50))
