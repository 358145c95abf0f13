"""The soak benchmark in short: cycles through the node, memory and wear per cycle."""

from __future__ import annotations

from pathlib import Path

from bench.soak import run


def test_cycles_through_the_node_fail_nothing_and_wear_every_cycle(tmp_path: Path) -> None:
    r = run(cycles=3, grid=9, out=tmp_path)
    assert r.steps == 210 and r.failed == 0
    assert len(r.wear_per_cycle) == 3 and min(r.wear_per_cycle) > 0
    # from rest the first cycle wears most, walking on rebuilds a film
    assert r.wear_per_cycle[0] > r.wear_per_cycle[-1]
    assert len(r.rss_mb) == 10 and max(r.rss_mb) < 600
