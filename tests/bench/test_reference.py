"""The converged reference of ``bench.reference``: Richardson extrapolation, the committed
records, and a coarse level regenerated from nothing and by resuming."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import pytest

import bench.reference as reference
import bench.reference_analysis as reference_analysis
import bench.reference_records as records
from bench.reference import run_level, settled
from bench.reference_analysis import reference_cycle
from bench.reference_records import Level, richardson


def test_richardson_recovers_a_known_limit_and_order() -> None:
    # q = 1 + 2 h^2 on halving h: order 2, limit 1
    e = richardson(1 + 2 * 0.4**2, 1 + 2 * 0.2**2, 1 + 2 * 0.1**2, (0.4, 0.2, 0.1))
    assert e.order == pytest.approx(2.0, abs=1e-9) and e.value == pytest.approx(1.0, abs=1e-12)
    # a non-constant ratio (41, 57, 81 nodes) and order 1.5
    h = (math.pi / 40, math.pi / 56, math.pi / 80)
    q1, q2, q3 = (3.0 - 5.0 * x**1.5 for x in h)
    e = richardson(q1, q2, q3, h)
    assert e.order == pytest.approx(1.5, abs=1e-6) and e.value == pytest.approx(3.0, abs=1e-9)
    assert e.error == pytest.approx(1.25 * abs(e.value - e.values[2]))


def test_outside_the_asymptotic_range_the_bar_is_honest() -> None:
    oscillating = richardson(23.6, 22.0, 22.3)
    assert math.isnan(oscillating.order) and oscillating.value == 22.3
    assert oscillating.error == pytest.approx(1.25 * 0.3)
    diverging = richardson(1.0, 2.0, 4.0)
    assert math.isnan(diverging.order) and diverging.error == pytest.approx(3.0)


def test_settled_needs_two_small_changes_in_a_row() -> None:
    assert not settled([10.0, 5.0], 0.01)
    assert not settled([10.0, 5.0, 4.99], 0.01)
    assert settled([10.0, 5.0, 4.99, 4.985], 0.01)


def test_the_committed_reference_loads_and_is_consistent() -> None:
    first = reference_cycle('first')
    n, p_max = np.asarray(first['n']), np.asarray(first['p_max'])
    assert n.shape == (records.SAMPLES_PER_CYCLE, 3) and p_max.shape == (70,)
    assert np.all(p_max > 1e6) and np.all(np.linalg.norm(n, axis=1) > 0.5)
    data = json.loads((records.RECORDS / 'subject01.json').read_text())
    wear = data['first']['wear']
    # the extrapolated value lies within its bar of the finest grid's
    assert abs(wear['value'] - wear['space']['values'][-1]) <= wear['error']
    assert first['wear'] == wear['value']


RECORD_RTOL = 1e-5
"""A regenerated record against the committed one. The solver stops at its tolerances
(tol_p 1e-5 on p_t, tol_N 1e-2 on the load), so a last-bit difference of the inputs on
another CPU can move where Newton stops (8.7e-8 relative in a cycle's wear was seen on an
AMD EPYC), and so can a linear solver's rounding (1.2e-6 in the second cycle's wear from an
LU without pivoting); 1e-5 is still far below any change of the model or of the scheme. On
one machine a resumed level is bit-identical to an uninterrupted one (asserted exactly)."""


def same_record(a: records.Record, b: records.Record, rtol: float = RECORD_RTOL) -> bool:
    """Whether the cycle wear and the first cycle's n and p_max agree within ``rtol``."""
    k = min(len(a.cycle_wear), len(b.cycle_wear))
    pairs = [
        (a.cycle_wear[:k], b.cycle_wear[:k]),
        (a.first['n'], b.first['n']),
        (a.first['p_max'], b.first['p_max']),
    ]
    return k > 0 and all(
        np.allclose(np.asarray(x), np.asarray(y), rtol=rtol, atol=0) for x, y in pairs
    )


def test_the_record_comparison_takes_the_last_bit_and_not_a_change() -> None:
    committed = records.load_record('subject01', Level(21, 2))
    assert committed is not None

    def nudged(change: Any) -> records.Record:
        return dataclasses.replace(
            committed,
            first={**committed.first, 'p_max': change(np.array(committed.first['p_max']))},
        )

    assert same_record(nudged(lambda p: np.nextafter(p, np.inf)), committed)
    assert not same_record(nudged(lambda p: p * (1 + 1e-4)), committed)


def test_a_coarse_level_regenerates_from_nothing_and_by_resuming(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    committed = records.load_record('subject01', Level(21, 2))
    assert committed is not None and len(committed.cycle_wear) >= 2
    monkeypatch.setattr(records, 'RECORDS', tmp_path / 'records')
    monkeypatch.setattr(reference, 'CHECKPOINTS', tmp_path / 'states')
    log = (tmp_path / 'log.txt').open('w')
    run_level('subject01', Level(21, 2), max_cycles=1, tol=0.01, log=log)
    again = run_level('subject01', Level(21, 2), max_cycles=2, tol=0.01, log=log)  # resumes
    assert same_record(again, committed)
    assert (tmp_path / 'states' / 'subject01-21x2.npz').is_file()
    # on this machine the resumed level is the uninterrupted one, to the bit
    monkeypatch.setattr(records, 'RECORDS', tmp_path / 'whole')
    monkeypatch.setattr(reference, 'CHECKPOINTS', tmp_path / 'whole-states')
    whole = run_level('subject01', Level(21, 2), max_cycles=2, tol=0.01, log=log)
    assert whole.cycle_wear == again.cycle_wear
    assert whole.latest == again.latest


def test_a_mass_conserving_level_is_played_and_recorded_under_its_condition(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    log = _ladder_in(tmp_path, monkeypatch)
    level = Level.parse('13x2j')
    assert level == Level(13, 2, 'euler', 'jfo') and level.name == '13x2j'
    jfo = run_level('subject01', level, max_cycles=1, tol=0.01, log=log)
    data = json.loads((tmp_path / 'records' / 'subject01-13x2j.json').read_text())
    assert data['cavitation'] == 'jfo' and data['parameters']['cavitation'] == 'jfo'
    loaded = records.load_record('subject01', level)
    assert loaded is not None and loaded.level == level
    with np.load(tmp_path / 'states' / 'subject01-13x2j.npz') as z:
        assert z['cavity'].shape == (13, 13) and np.max(z['cavity']) > 0.0
    paper = run_level('subject01', Level(13, 2), max_cycles=1, tol=0.01, log=log)
    paper_record = records.load_record('subject01', Level(13, 2))
    assert paper_record is not None and paper_record.level.cavitation == 'reynolds'
    # the mass-conserving condition wears more on this grid (39.2 against 35.9)
    assert jfo.cycle_wear[0] > 1.05 * paper.cycle_wear[0]
    with pytest.raises(SystemExit, match='j at the end'):
        Level.parse('13j2')
    # the paper's reference never takes a mass-conserving level, however fine
    finer = records.Record('subject01', Level.parse('21x2j'), [30.0], {}, {}, 0.0, False)
    records.write(records.record_path('subject01', finer.level), json.dumps(finer.to_json()))
    assert reference_analysis.finest('subject01', 'first').level == Level(13, 2)
    assert reference_analysis.finest('subject01', 'first', 'jfo').level == finer.level


def test_a_solved_backward_euler_level_finds_the_marched_periodic_state(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``NpK``: backward Euler with its periodic state solved for, here under the
    mass-conserving condition: the state that marching settles to."""
    log = _ladder_in(tmp_path, monkeypatch)
    level = Level.parse('13p2j')
    assert level == Level(13, 2, 'euler-solved', 'jfo') and level.name == '13p2j'
    assert level.parameters['tol_N'] == records.TIGHT['tol_N']
    assert 'time_scheme' not in level.parameters
    solved = run_level('subject01', level, max_cycles=16, tol=1e-3, log=log)
    data = json.loads((tmp_path / 'records' / 'subject01-13p2j.json').read_text())
    assert data['scheme'] == 'euler-solved' and data['time_scheme'] == 'euler'
    assert records.load_record('subject01', level).level == level  # type: ignore[union-attr]
    marched_level = Level(13, 2, 'euler', 'jfo')
    marched = run_level('subject01', marched_level, 30, 1e-4, log=log, times=3)
    assert solved.done and marched.done
    assert solved.periodic_wear == pytest.approx(marched.periodic_wear, rel=1e-3)


def test_a_bdf2_level_solves_for_its_periodic_state_and_resumes_to_the_bit(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(records, 'RECORDS', tmp_path / 'records')
    monkeypatch.setattr(reference, 'CHECKPOINTS', tmp_path / 'states')
    log = (tmp_path / 'log.txt').open('w')
    level = Level.parse('13b2')
    assert level == Level(13, 2, 'bdf2') and level.name == '13b2'
    run_level('subject01', level, max_cycles=3, tol=1e-3, log=log)
    resumed = run_level('subject01', level, max_cycles=16, tol=1e-3, log=log)
    monkeypatch.setattr(reference, 'CHECKPOINTS', tmp_path / 'whole')
    monkeypatch.setattr(records, 'RECORDS', tmp_path / 'whole-records')
    whole = run_level('subject01', level, max_cycles=16, tol=1e-3, log=log)
    assert resumed.done and whole.done
    assert resumed.cycle_wear == whole.cycle_wear
    data = json.loads((tmp_path / 'records' / 'subject01-13b2.json').read_text())
    assert data['time_scheme'] == 'bdf2' and data['parameters']['tol_N'] == records.TIGHT['tol_N']
    assert data['periodic_mm3_per_year'] == pytest.approx(
        np.mean(data['cycle_wear_mm3_per_year'][-3:])
    )


def _ladder_in(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> TextIO:
    """Records, states and kept states of the ladder under ``tmp_path``; the progress log."""
    monkeypatch.setattr(records, 'RECORDS', tmp_path / 'records')
    monkeypatch.setattr(reference, 'CHECKPOINTS', tmp_path / 'states')
    monkeypatch.setattr(reference, 'KEPT', tmp_path / 'records' / 'states')
    return (tmp_path / 'log.txt').open('w')


def test_an_unsettled_level_goes_on_from_its_committed_state_in_another_checkout(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    log = _ladder_in(tmp_path, monkeypatch)
    level = Level.parse('13b2')
    first = run_level('subject01', level, max_cycles=3, tol=1e-9, log=log)
    assert not first.done and len(first.cycle_wear) == 3
    kept = reference.keep('subject01', level)
    assert kept.is_file()
    # another checkout: the build directory is gone, the record and the kept state are not
    import shutil

    shutil.rmtree(tmp_path / 'states')
    again = run_level('subject01', level, max_cycles=5, tol=1e-9, log=log)
    assert again.cycle_wear[:3] == first.cycle_wear
    assert len(again.cycle_wear) == 5 and again.extra['cycles_played'] == 5
    # the continuation is the walk on from the kept state: within the level's noise of the
    # uninterrupted iteration
    assert again.cycle_wear[-1] == pytest.approx(first.cycle_wear[-1], rel=0.05)


def test_a_bdf2_level_starts_from_the_periodic_state_of_a_coarser_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    log = _ladder_in(tmp_path, monkeypatch)
    coarse, fine = Level.parse('13b2'), Level.parse('17b2')
    with pytest.raises(SystemExit, match='13b2: no settled periodic state'):
        run_level('subject01', fine, max_cycles=8, tol=1e-3, log=log, start_from=coarse)
    run_level('subject01', coarse, max_cycles=16, tol=1e-3, log=log)
    with pytest.raises(SystemExit, match='marched level'):
        run_level('subject01', Level(17, 2), 8, 1e-3, log=log, start_from=coarse)
    rec = run_level('subject01', fine, max_cycles=16, tol=1e-3, log=log, start_from=coarse)
    assert rec.done and rec.extra['started_from'] == '13b2' and not rec.from_rest
    data = json.loads((tmp_path / 'records' / 'subject01-17b2.json').read_text())
    assert data['started_from'] == '13b2'
    # its first cycle is no first cycle from rest: the finest record of 'first' skips it
    assert reference_analysis.finest('subject01', 'first').level == coarse
