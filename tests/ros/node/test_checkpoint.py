"""Checkpoint files: round trip, atomic writes, clear errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.node import checkpoint
from hip_mehl_ros.node.projection import Activity
from solver import Parameters, Solver


def _checkpoint() -> checkpoint.Checkpoint:
    s = Solver(Parameters(n_theta=11, n_phi=11))
    s.step(load=[100.0, 1500.0, -400.0], omega=[0.2, -0.3, 1.5], dt=0.0157)
    config = {'solver': s.parameters.to_dict(), 'node': {'max_dt': 0.25}}
    history = ((0.0, 0.0), (0.0157, 2e-18))
    return checkpoint.Checkpoint(
        s.state, 1_015_700_000, 1, history, config, Activity(12.5, 0.25, 3)
    )


def test_round_trip_is_exact_and_leaves_no_temporary_file(tmp_path: Path) -> None:
    cp = _checkpoint()
    path = tmp_path / 'live.npz'
    checkpoint.save(path, cp)
    checkpoint.save(path, cp)  # over an existing one
    back = checkpoint.load(path)
    before, after = cp.state.to_arrays(), back.state.to_arrays()
    assert all(np.array_equal(before[k], after[k]) for k in before)
    assert (back.last_ns, back.steps, back.wear_history) == (
        cp.last_ns,
        cp.steps,
        cp.wear_history,
    )
    assert back.config == cp.config and back.activity == Activity(12.5, 0.25, 3)
    assert sorted(p.name for p in tmp_path.iterdir()) == ['live.npz']


@pytest.mark.parametrize('content', [b'', b'not a checkpoint', None])
def test_a_file_that_is_not_a_checkpoint_is_named(tmp_path: Path, content: bytes | None) -> None:
    path = tmp_path / 'broken.npz'
    if content is None:  # an npz without the checkpoint's metadata
        np.savez(path, pressure=np.zeros(3))
    else:
        path.write_bytes(content)
    with pytest.raises(HipMehlError, match=rf'{path}: not a hip-mehl checkpoint'):
        checkpoint.load(path)
