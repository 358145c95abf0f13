"""Cycle jumping: the worn cup fed back over many cycles, against marching every cycle."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from solver import ParameterError, Parameters, Solver, SolverError, settings
from solver.gait import cup_frame_inputs
from solver.lifetime import GROWTH, History, Record, jump_size, lifetime, volume
from solver.periodic import Gait, periodic, play_cycle

WEAR_SCALE = 1e3
"""The wear factor raised so that 240 cycles wear 30 um: the geometry changes within a test.
At 1e4 the cup recedes by a micron a cycle, and marching wears 4-5 % more than the periodic
cycle of the cup it passes through (the receding surface drains the film): a rate effect
that real wear, 1e-4 um a cycle, does not have."""


@pytest.fixture(scope='module')
def case() -> tuple[Parameters, Gait, object]:
    P = Parameters(**{**settings.DEFAULT, 'n_theta': 13, 'n_phi': 13, 'grid_grading': 1.0})
    P = replace(P, wear_factor=P.wear_factor * WEAR_SCALE)
    N, W, dt = cup_frame_inputs(P, samples_per_cycle=30)
    gait = Gait(N, W, dt, np.zeros(3))
    start = periodic(P, gait, tol=1e-3, frozen_wear=True).state
    return P, gait, start


def test_the_jumped_history_follows_marching_every_cycle(case: tuple) -> None:
    P, gait, start = case
    s = Solver(P)
    s.restore(start)
    marched = {}
    for c in range(1, 241):
        play_cycle(s, gait)
        if c in (120, 240):
            u = s.state.wear_depth
            marched[c] = (volume(P, s, u), float(u.max()))
    h = lifetime(P, gait, 240, depth_step=2.5e-6, start=start)
    cycles = [r.cycles for r in h.records]
    assert len(h.records) < 240 / 4 and h.cycles == 240
    for c, (V, depth) in marched.items():
        assert np.interp(c, cycles, [r.volume for r in h.records]) == pytest.approx(V, rel=0.02)
        assert np.interp(c, cycles, [r.penetration for r in h.records]) == pytest.approx(
            depth, rel=0.02
        )
    # the cup conforms: the contact grows as it wears
    assert h.records[-1].contact_area > h.records[0].contact_area
    assert h.records[-1].penetration > 2 * P.boundary_layer * 100


def test_the_volume_is_the_integral_of_the_depth_through_every_jump(case: tuple) -> None:
    P, gait, start = case
    s = Solver(P)
    seen: list[History] = []
    h = lifetime(P, gait, 60, depth_step=5e-6, start=start, after_jump=seen.append)
    assert len(seen) == len(h.records) >= 3
    for k, hist in enumerate(seen):
        assert hist.records[-1].volume == volume(P, s, hist.depth)
        added = hist.state.wear_depth - hist.depth
        assert np.all(added >= 0)
        assert hist.records[-1].step > 0 or k == len(seen) - 1
        # the jump is the measured cycle's depth times its length (first order)
        assert np.allclose(added, hist.records[-1].step * hist.du, rtol=0, atol=1e-18)


def test_a_saved_history_resumes_bit_identically(case: tuple) -> None:
    P, gait, start = case
    saved: list[dict] = []
    whole = lifetime(
        P, gait, 40, depth_step=5e-6, start=start, after_jump=lambda h: saved.append(h.to_arrays())
    )
    again = lifetime(P, gait, 40, depth_step=5e-6, resume=History.from_arrays(saved[1]))
    assert again.records == whole.records
    for name, v in whole.state.to_arrays().items():
        assert np.array_equal(v, again.state.to_arrays()[name]), name


def test_a_cup_worn_through_is_refused(case: tuple) -> None:
    P, gait, start = case
    with pytest.raises(SolverError, match='through the cup'):
        lifetime(P, gait, 1e9, depth_step=20e-3, start=start)


def test_the_jump_is_bounded_by_the_depth_and_by_its_growth() -> None:
    du = np.array([1e-9, 4e-9])
    assert jump_size(du, 4e-6, 0.0, 1e9) == pytest.approx(1000)
    assert jump_size(du, 4e-6, 100.0, 1e9) == GROWTH * 100
    assert jump_size(du, 4e-6, 0.0, 250.0) == 250.0
    assert jump_size(du, 1e-12, 0.0, 1e9) == 1.0  # at least the measured cycle


def _history(rates: list[float], years: list[float]) -> History:
    """A history with these per-cycle wears (m^3) at these ages, 1e6 cycles a year."""
    vol, recs = 0.0, []
    for k, (w, y) in enumerate(zip(rates, years, strict=True)):
        if k:
            vol += rates[k - 1] * (y - years[k - 1]) * 1e6
        recs.append(Record(y * 1e6, vol, 0.0, w, 0.0, 0.0, 1, True, 0.0))
    return History(tuple(recs), Solver(Parameters(n_theta=7, n_phi=7)).state)


def test_the_rate_departs_from_the_first_years_where_it_changes_by_a_tenth() -> None:
    h = _history([3e-14] * 3 + [2.5e-14, 2.5e-14], [0.0, 1.0, 2.0, 3.0, 4.0])
    assert h.departure_year() == pytest.approx(2.0 + 0.1 / (1 / 6))  # |rate change| 0 -> 1/6
    assert np.isnan(_history([3e-14] * 3, [0.0, 1.0, 2.0]).departure_year())
    assert np.isnan(_history([3e-14, 1e-14], [0.0, 0.5]).departure_year())


def test_bad_settings_are_refused_by_name(case: tuple) -> None:
    P, gait, _ = case
    with pytest.raises(ParameterError, match='lifetime order'):
        lifetime(P, gait, 10, order=3)
    with pytest.raises(ParameterError, match='depth_step'):
        lifetime(P, gait, 10, depth_step=0.0)
