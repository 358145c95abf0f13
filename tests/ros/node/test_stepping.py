"""One sample solved from its messages, without ROS: the stream's state and the answer."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from hip_mehl_ros import convert
from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.node.stepping import Settings, Step, Stepper, Unsolved
from solver import Parameters, Solver

SETTINGS = Settings(1.1 / 70, 0.25, 'hip', 20000.0, 1.1, 0.05, 2.0)
P = Parameters(n_theta=11, n_phi=11, substeps=2)


def _sample(
    ns: int, force: tuple[float, float, float] = (100.0, 1500.0, -400.0)
) -> tuple[Any, Any]:
    return convert.input_messages(convert.Sample(ns, np.array(force), np.array([0.2, -0.3, 1.5])))


def test_samples_step_on_with_dt_from_their_stamps() -> None:
    stepper = Stepper(Solver(P))
    first = stepper.solve(*_sample(1_000_000_000), SETTINGS, lag=0.0, backlog=0)
    second = stepper.solve(*_sample(1_020_000_000), SETTINGS, lag=0.5, backlog=3)
    assert isinstance(first, Step) and isinstance(second, Step)
    assert first.dt == SETTINGS.first_dt and second.dt == pytest.approx(0.02)
    assert math.isnan(first.real_time_factor) and second.real_time_factor > 0
    assert (second.lag, second.backlog, second.note) == (0.5, 3, 'converged')
    assert stepper.steps == 2 and stepper.last_ns == 1_020_000_000
    assert second.result.wear_volume > first.result.wear_volume > 0


def test_a_refused_sample_leaves_the_stream_as_it_was() -> None:
    stepper = Stepper(Solver(P))
    stepper.solve(*_sample(1_000_000_000), SETTINGS, lag=0.0, backlog=0)
    before = stepper.solver.state.to_arrays()
    out = stepper.solve(*_sample(1_020_000_000, (0.0, 30000.0, 0.0)), SETTINGS, 0.0, 0)
    assert isinstance(out, Unsolved) and 'above max_load' in out.error
    assert np.all(np.isnan(out.N_ref))  # refused before the cup frame
    stale = stepper.solve(*_sample(900_000_000), SETTINGS, 0.0, 0)
    assert isinstance(stale, Unsolved) and 'does not follow' in stale.error
    assert np.all(np.isfinite(stale.N_ref))  # in the cup frame: refused after the frames
    after = stepper.solver.state.to_arrays()
    assert all(np.array_equal(before[k], after[k]) for k in before)
    assert stepper.steps == 1 and stepper.last_ns == 1_000_000_000


def test_a_gap_beyond_max_dt_is_a_dropout() -> None:
    stepper = Stepper(Solver(P))
    stepper.solve(*_sample(1_000_000_000), SETTINGS, 0.0, 0)
    out = stepper.solve(*_sample(2_000_000_000), SETTINGS, 0.0, 0)
    assert isinstance(out, Step) and out.dropout and out.dt == SETTINGS.first_dt
    assert 'dropout' in out.note


def test_a_checkpoint_goes_on_the_stream_and_one_of_other_parameters_is_refused() -> None:
    stepper = Stepper(Solver(P))
    stepper.solve(*_sample(1_000_000_000), SETTINGS, 0.0, 0)
    cp = stepper.checkpoint({'solver': P.to_dict()})
    again = Stepper(Solver(P))
    again.resume(cp, 'cp.npz')
    assert (again.steps, again.last_ns) == (1, 1_000_000_000)
    a = stepper.solve(*_sample(1_020_000_000), SETTINGS, 0.0, 0)
    b = again.solve(*_sample(1_020_000_000), SETTINGS, 0.0, 0)
    assert isinstance(a, Step) and isinstance(b, Step)
    assert np.array_equal(a.result.pressure, b.result.pressure)
    other = Stepper(Solver(Parameters(n_theta=11, n_phi=11, substeps=2, clearance=9e-5)))
    with pytest.raises(HipMehlError, match=r'cp.npz: written with other solver parameters: '):
        other.resume(cp, 'cp.npz')


def test_overlapped_begins_the_next_item_before_it_publishes_the_last() -> None:
    from hip_mehl_ros.node.stepping import overlapped

    queue = [1, 2, 3]
    events: list[str] = []

    def take() -> int | None:
        return queue.pop(0) if queue else None

    def poll() -> int | None:
        return queue.pop(0) if queue else None

    def begin(k: int) -> int:
        events.append(f'begin {k}')
        return k

    def end(k: int) -> int:
        events.append(f'end {k}')
        return k

    overlapped(take, poll, begin, end, lambda k: events.append(f'publish {k}'))
    assert events == [
        'begin 1', 'end 1', 'begin 2', 'publish 1', 'end 2', 'begin 3', 'publish 2', 'end 3',
        'publish 3',
    ]  # fmt: skip
    # nothing queued behind an item: it is published before the next is waited for
    queue[:] = [4]
    events.clear()
    overlapped(take, lambda: None, begin, end, lambda k: events.append(f'publish {k}'))
    assert events == ['begin 4', 'end 4', 'publish 4']


def test_a_begun_step_ends_as_a_whole_one() -> None:
    """Begun and ended apart (the solver may solve in between), a step is the step."""
    a, b = Stepper(Solver(P)), Stepper(Solver(P))
    for ns in (1_000_000_000, 1_020_000_000):
        whole = a.solve(*_sample(ns), SETTINGS, lag=0.0, backlog=0)
        started = b.begin(*_sample(ns), SETTINGS, lag=0.0, backlog=0)
        assert not isinstance(started, Unsolved)
        apart = b.end(started, SETTINGS)
        assert isinstance(whole, Step) and isinstance(apart, Step)
        assert np.array_equal(whole.result.pressure, apart.result.pressure)
    refused = b.begin(*_sample(1_010_000_000), SETTINGS, lag=0.0, backlog=0)
    assert isinstance(refused, Unsolved) and 'HipMehlError' in refused.error
    assert b.last_ns == 1_020_000_000 and b.steps == 2
