"""The load benchmark in short: 1 kHz into a node that cannot keep up loses nothing."""

from __future__ import annotations

from pathlib import Path

from bench.load import header_ns, run, stream_stamp_ns
from hip_mehl_ros.recording import bags
from hip_mehl_ros.topics import TWIST_TOPIC, WRENCH_TOPIC


def _missing_inputs(out: Path, count: int, rate: float) -> dict[str, list[int]]:
    """The sample indices of a run's stream absent from its recording, per input topic."""
    missing = {}
    for topic in (WRENCH_TOPIC, TWIST_TOPIC):
        recorded = {header_ns(m) for _, m in bags.echo(out, topic, arrays=False)}
        missing[topic] = [k for k in range(count) if stream_stamp_ns(k, rate) not in recorded]
    return missing


def test_a_1khz_stream_is_recorded_whole_and_answered_sample_by_sample(tmp_path: Path) -> None:
    r = run(rate=1000.0, seconds=1.0, grid=9, max_backlog=100_000, out=tmp_path / 'rec')
    assert r.published == 1000
    assert r.recorded_inputs == 1000, _missing_inputs(tmp_path / 'rec', 1000, 1000.0)
    assert r.answered == 1000  # every sample has its answer, after the stream stopped
    # solved, or (rarely, under this load) answered as unpaired: nothing is refused else
    assert r.refused == r.unpaired and r.solved >= 950
    assert max(r.backlog) > 0 and max(r.lag_s) > 0.0  # it could not keep up, and said so
    assert max(r.rss_mb) < 600


def test_past_max_backlog_the_excess_is_refused_and_still_recorded(tmp_path: Path) -> None:
    r = run(rate=1000.0, seconds=0.5, grid=9, max_backlog=20, out=tmp_path / 'rec')
    assert r.recorded_inputs == 500, _missing_inputs(tmp_path / 'rec', 500, 1000.0)
    assert r.answered == 500
    assert r.refused - r.unpaired > 0  # the excess past max_backlog
