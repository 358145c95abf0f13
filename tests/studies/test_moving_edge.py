"""The moving-edge study: its rows, and a ladder that resumes from its record."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from studies.moving_edge import main, rung


def test_the_ladder_halves_the_spacing_at_every_distance_a_rung() -> None:
    """Each rung one level finer and twice the reach: the spacing at a distance d from an
    edge, about d over the reach, halves with the finest one."""
    for k in range(5):
        (l0, r0), (l1, r1) = rung(k), rung(k + 1)
        assert (l1, r1) == (l0 + 1, 2 * r0)


def test_a_ladder_resumes_from_its_record(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    record = tmp_path / 'edge.jsonl'
    main(['--rungs', '0', '0', '--even', '101', '--record', str(record)])
    first = capsys.readouterr().out
    rows = [json.loads(line) for line in record.read_text().splitlines()]
    assert [(r['kind'], r['size']) for r in rows] == [('refined', 0), ('even', 101)]
    refined, even = rows
    assert refined['finest_um'] == pytest.approx(55.3, abs=0.1)
    assert even['nodes'] == 101 and refined['nodes'] > 51
    assert all(len(r['fluid_steps']) == 40 and r['contact'] > 10 * r['fluid'] for r in rows)
    # again: nothing is run twice, and the rows printed are those recorded
    main(['--rungs', '0', '1', '--even', '101', '--record', str(record)])
    again = capsys.readouterr().out
    assert again.count('(recorded)') == 2 and '(recorded)' not in first
    assert len(record.read_text().splitlines()) == 3
