"""A replay killed with SIGKILL mid-run: ``bag repair`` recovers its recording and
``replay --resume`` finishes from the checkpoint with the uninterrupted run's wear field."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from hip_mehl_ros.cli import main
from hip_mehl_ros.node import checkpoint
from hip_mehl_ros.recording import bags

HIP_MEHL = [sys.executable, '-c', 'import sys; from hip_mehl_ros.cli import main; sys.exit(main())']
BAG = Path(__file__).parents[3] / 'bags' / 'subject01-1cycle'
SETTING = ['--grid', '21x21', '--param', 'substeps=4', '--quiet']
MCAP_HEADER = 64
"""More bytes than an MCAP file's magic and header (43): a file longer than this holds a
closed chunk."""


def _steps(path: Path) -> int:
    try:
        return checkpoint.load(path).steps
    except Exception:  # not written yet, or being replaced
        return 0


def _size(run: Path) -> int:
    """The bytes of the recording in ``run`` on disk: it grows by a chunk at a time (the
    recorder closes one at least every second); before the first a kill loses every
    message, as documented."""
    return sum(f.stat().st_size for f in run.glob('*.mcap'))


def test_kill_9_then_repair_then_resume_gives_the_uninterrupted_wear(tmp_path: Path) -> None:
    whole = tmp_path / 'whole.npz'
    assert (
        main(
            [
                'replay',
                str(BAG),
                '--out',
                str(tmp_path / 'whole'),
                *SETTING,
                '--param',
                f'checkpoint={whole}',
            ]
        )
        == 0
    )
    reference = checkpoint.load(whole)
    assert reference.steps == 70

    cp = tmp_path / 'live.npz'
    run = tmp_path / 'killed'
    proc = subprocess.Popen(
        [
            *HIP_MEHL,
            'replay',
            str(BAG),
            '--out',
            str(run),
            *SETTING,
            '--param',
            f'checkpoint={cp}',
            '--param',
            'checkpoint_every=1',
            # at half the bag's speed (about 2.5 s) the run outlasts a chunk after step 25
            '--rate',
            '0.5',
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=os.environ.copy(),
    )
    end = time.monotonic() + 120
    while _steps(cp) < 25:
        assert proc.poll() is None, 'the replay ended before it was killed'
        assert time.monotonic() < end, 'no checkpoint of 25 steps within 120 s'
        time.sleep(0.02)
    # a chunk closed after that step holds answers (the first may close before the
    # solver's first answer, holding inputs only)
    size = _size(run)
    while _size(run) <= max(size, MCAP_HEADER):
        assert proc.poll() is None, 'the replay ended before it was killed'
        assert time.monotonic() < end, 'no chunk after step 25 within 120 s'
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    killed_at = checkpoint.load(cp).steps
    assert 25 <= killed_at < 70

    # the killed recording: no metadata.yaml; repair restores it (all but its last ~1 s)
    assert not (run / 'metadata.yaml').exists()
    assert main(['bag', 'repair', str(run)]) == 0
    recovered = bags.info(tmp_path / 'killed-repaired')['topics']
    # the node publishes a step's answers, then writes its checkpoint: a kill between the
    # two leaves one answer more in the recording than steps in the checkpoint
    assert 0 < recovered['/mehl/wear']['count'] <= killed_at + 1

    # resume: the samples the checkpoint has solved are skipped, the rest are solved
    assert (
        main(
            ['replay', str(BAG), '--out', str(tmp_path / 'resumed'), *SETTING, '--resume', str(cp)]
        )
        == 0
    )
    final = checkpoint.load(cp)
    assert final.steps == 70 and final.last_ns == reference.last_ns
    state = bags.info(tmp_path / 'resumed')['topics']['/mehl/state']['count']
    assert state == 70 - killed_at
    u, u_ref = final.state.wear_depth, reference.state.wear_depth
    assert np.max(np.abs(u - u_ref)) <= 1e-9 * np.max(np.abs(u_ref))


def test_resume_needs_a_checkpoint_with_samples_left(tmp_path: Path, capsys) -> None:
    assert main(['replay', str(BAG), '--resume', str(tmp_path / 'none.npz'), '--quiet']) == 2
    assert 'no such checkpoint' in capsys.readouterr().err
