"""Gait cycles from the OpenSim data and the ISO-style waveform."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from solver import InputError, Parameters, hip_to_cup
from solver.gait import PeriodicSignal, make_cycle
from solver.gait.cycle import heel_strikes, iso_load
from solver.gait.record import default_data_dir
from solver.gait.storage import read_storage


def test_subject01_heel_strikes() -> None:
    grf = read_storage(default_data_dir() / 'subject01_walk1_grf.mot')
    hs = heel_strikes(grf.column('time'), grf.column('ground_force_vy'))
    assert hs[0] == pytest.approx(0.618, abs=3e-3)
    assert hs[1] == pytest.approx(1.853, abs=3e-3)


def test_derived_angular_velocity_is_periodic_and_smooth() -> None:
    c = make_cycle('opensim-subject01', samples_per_cycle=200)
    W = c.omega
    # periodic: the cycle closes on itself, and the rates integrate to zero
    step = np.abs(np.diff(np.vstack([W, W[:1]]), axis=0))
    assert step[-1].max() < 3 * np.median(step, axis=0).max() + 1e-12
    assert np.allclose(W.mean(axis=0), 0.0, atol=1e-9)
    # flexion rate of walking: about +-3 rad/s at most
    assert 1.0 < np.abs(W[:, 2]).max() < 5.0


def test_fourier_derivative_is_exact_for_a_sine() -> None:
    t = np.linspace(0.0, 1.2, 73)
    y = np.sin(2 * np.pi * t / 1.2) + 0.3 * np.cos(4 * np.pi * t / 1.2)
    s = PeriodicSignal.fit(t, y, period=1.2, harmonics=6)
    tt = np.linspace(0.0, 1.2, 11)
    dy = (2 * np.pi / 1.2) * np.cos(2 * np.pi * tt / 1.2) - 0.3 * (4 * np.pi / 1.2) * np.sin(
        4 * np.pi * tt / 1.2
    )
    assert np.allclose(s(tt, derivative=1)[:, 0], dy, atol=2e-3 * np.abs(dy).max())


def test_walking_load_points_proximally_and_medially() -> None:
    for source in ('opensim-subject01', 'opensim-normal', 'iso14242'):
        c = make_cycle(source)
        stance = c.load[np.linalg.norm(c.load, axis=1) > 1000.0]
        assert stance.size, source
        assert np.all(stance[:, 1] > 0), source  # proximal
        assert np.all(stance[:, 2] < 0), source  # medial (z is lateral)
        P = Parameters()
        assert np.all(hip_to_cup(stance, P.inclination, P.anteversion)[:, 1] > 0), source


def test_subject01_load_matches_the_provenance() -> None:
    c = make_cycle('opensim-subject01', samples_per_cycle=400)
    bw = 72.6 * 9.80665
    F = np.linalg.norm(c.load, axis=1) / bw
    phase = c.time / c.period
    assert F.max() == pytest.approx(3.75, rel=0.05)
    assert phase[np.argmax(F)] == pytest.approx(0.52, abs=0.03)
    first = F[phase < 0.3]
    assert first.max() == pytest.approx(2.66, rel=0.06)
    assert c.period == pytest.approx(1.235, abs=3e-3)


def test_normalised_cycle_scales_to_the_period() -> None:
    a = make_cycle('opensim-normal', period=1.1)
    b = make_cycle('opensim-normal', period=2.2)
    assert np.allclose(a.angles, b.angles)
    assert np.allclose(a.omega, 2.0 * b.omega)
    assert a.time[-1] == pytest.approx(1.1 * 69 / 70)
    assert np.degrees(a.angles[:, 0]).max() == pytest.approx(25.3, abs=0.5)


def test_iso_waveform_shape() -> None:
    s = np.linspace(0, 1, 1001)[:-1]
    W = iso_load(s)
    assert W.max() == pytest.approx(3000.0, rel=1e-6)
    assert W[s > 0.7].max() == pytest.approx(300.0, rel=1e-6)
    c = make_cycle('iso14242', samples_per_cycle=500)
    deg = np.degrees(c.angles)
    assert deg[:, 0].max() == pytest.approx(25, abs=0.3) and deg[:, 0].min() == pytest.approx(
        -18, abs=0.3
    )
    assert deg[:, 1].max() == pytest.approx(7, abs=0.3) and deg[:, 1].min() == pytest.approx(
        -4, abs=0.3
    )
    assert deg[:, 2].max() == pytest.approx(2, abs=0.3) and deg[:, 2].min() == pytest.approx(
        -10, abs=0.3
    )
    assert c.period == 1.0


def test_rate_and_cycles() -> None:
    c = make_cycle('opensim-subject01', samples_per_cycle=35, cycles=3)
    assert c.time.size == 105
    assert np.allclose(c.load[:35], c.load[35:70])
    assert np.allclose(np.diff(c.time), c.period / 35)


def test_left_side_and_errors() -> None:
    left = make_cycle('opensim-normal', side='left')
    right = make_cycle('opensim-normal', side='right')
    assert not np.allclose(left.angles, right.angles)
    with pytest.raises(InputError, match='right hip only'):
        make_cycle('opensim-subject01', side='left')
    with pytest.raises(InputError, match="unknown gait source 'walk'"):
        make_cycle('walk')
    with pytest.raises(InputError, match='no "endheader" line'):
        read_storage(default_data_dir() / 'PROVENANCE.md')


def test_the_default_data_ships_inside_the_repository(monkeypatch: pytest.MonkeyPatch) -> None:
    """A user's clone has no ``../shared``: the default data dir lies in the package, holds
    every file the sources read, and keeps the licence beside them."""
    monkeypatch.delenv('HIP_MEHL_DATA', raising=False)
    root = Path(__file__).resolve().parents[3]
    data = default_data_dir()
    assert data.resolve().is_relative_to(root)
    for name in (
        'subject01_walk1_grf.mot',
        'subject01_walk1_ik.mot',
        'subject01_walk1_joint_reaction.sto',
        'normal_gait_cycle.mot',
    ):
        assert (data / name).is_file(), name
    assert 'CC BY 3.0' in (data / 'PROVENANCE.md').read_text()
    monkeypatch.setenv('HIP_MEHL_DATA', '/elsewhere/opensim')
    assert default_data_dir() == Path('/elsewhere/opensim')


def test_a_cycle_cut_to_some_samples_keeps_them_and_its_provenance() -> None:
    c = make_cycle('opensim-subject01', samples_per_cycle=70)
    part = c.samples(slice(10, 20))
    assert np.array_equal(part.time, c.time[10:20]) and part.load.shape == (10, 3)
    assert np.array_equal(part.angles, c.angles[10:20]) and part.metadata() == {
        **c.metadata(),
        'samples': '10',
    }
