"""A day of activity as an instrumented hip streams it."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from solver import InputError
from solver.activity import load_profile
from solver.gait.cycle import BODY_WEIGHT_SUBJECT01
from solver.gait.day import (
    RISE_PEAK_BW,
    SITTING_LOAD_BW,
    STAIRS_LOAD,
    build_day,
)

BW = BODY_WEIGHT_SUBJECT01


@pytest.fixture(scope='module')
def day():  # type: ignore[no-untyped-def]
    return build_day(load_profile(None), bouts=20, rest_cap=5.0)


def test_a_day_has_the_activities_of_its_bouts_in_order(day) -> None:  # type: ignore[no-untyped-def]
    counts = day.counts()
    assert counts['lying'] == 2 and counts['standing'] + counts['sitting'] == 20
    assert counts['sit-to-stand'] == counts['sitting'] == 10
    assert counts['stairs'] == 2
    assert sum(counts[k] for k in ('walk slow', 'walk normal', 'walk fast')) == 18
    seg = day.segments
    assert seg[0].activity == seg[-1].activity == 'lying'
    assert all(a.stop == b.start for a, b in itertools.pairwise(seg))
    assert seg[-1].stop == len(day.t)
    # every sit is followed by getting up
    for a, b in itertools.pairwise(seg):
        if a.activity == 'sitting':
            assert b.activity == 'sit-to-stand'


def test_the_loads_are_the_activities_peaks(day) -> None:  # type: ignore[no-untyped-def]
    act = np.array(day.activity())
    F = np.linalg.norm(day.load, axis=1)
    walk = F[act == 'walk normal'].max()
    assert F[act == 'stairs'].max() == pytest.approx(STAIRS_LOAD * walk, rel=0.02)
    assert F[act == 'sit-to-stand'].max() == pytest.approx(RISE_PEAK_BW * BW, rel=0.01)
    assert np.allclose(F[act == 'sitting'], SITTING_LOAD_BW * BW)
    assert np.all(F[act == 'lying'] == 0) and np.all(day.omega[act == 'lying'] == 0)
    # getting up extends the hip from 90 degrees of flexion to none
    rise = day.segments[[s.activity for s in day.segments].index('sit-to-stand')]
    dt = np.diff(day.t[rise.start - 1 : rise.stop])
    assert np.sum(day.omega[rise.start : rise.stop, 2] * dt) == pytest.approx(-np.pi / 2, rel=0.01)


def test_the_stream_never_drops_out_and_its_times_survive_a_csv(
    day,
    tmp_path: Path,  # type: ignore[no-untyped-def]
) -> None:
    dt = np.diff(day.t)
    assert np.all(dt > 0) and dt.max() <= 0.25  # the node's max_dt: no sample is a dropout
    rows = np.loadtxt(day.write_csv(tmp_path / 'day.csv'), delimiter=',')
    assert np.array_equal(np.round(rows[:, 0] * 1e9).astype(np.int64), day.stamps_ns())
    again = build_day(load_profile(None), bouts=20, rest_cap=5.0)
    assert np.array_equal(again.load, day.load) and again.segments == day.segments


def test_a_bad_day_is_refused_by_name() -> None:
    with pytest.raises(InputError, match='day: bouts = 0'):
        build_day(load_profile(None), bouts=0)
