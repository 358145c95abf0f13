"""The user-file importer: column mapping, units, malformed lines."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from solver import InputError
from solver.gait import make_cycle
from solver.gait.csv_import import read_csv

FIXTURE = Path(__file__).parent / 'fixtures' / 'orthoload_style.txt'


def test_orthoload_style_file_with_a_malformed_line() -> None:
    g = read_csv(FIXTURE, load_unit='%BW', body_weight=800.0)
    assert g.time.size == 10  # 11 data lines, one malformed
    assert len(g.skipped) == 1 and 'orthoload_style.txt:6: malformed line skipped' in g.skipped[0]
    assert g.load[0] == pytest.approx([80.0, -40.0, 800.0])  # %BW x 800 N / 100
    assert g.angles is None and g.omega is None


def test_axes_and_columns_mapping(tmp_path: Path) -> None:
    f = tmp_path / 'own.csv'
    f.write_text(
        'ms,A,B,C,flex,add,rot\n'
        + '\n'.join(
            f'{k * 100},{k},{2 * k},{3 * k},{10 * np.sin(k)},{np.cos(k)},{0.5 * k}'
            for k in range(12)
        )
    )
    g = read_csv(
        f,
        columns={
            'time': 'ms',
            'fx': 'A',
            'fy': 'B',
            'fz': 'C',
            'flexion': 'flex',
            'adduction': 'add',
            'rotation': 'rot',
        },
        time_unit='ms',
        axes='-z,x,y',
        angle_unit='deg',
    )
    assert g.time[1] == pytest.approx(0.1)
    k = 2
    assert g.load[k] == pytest.approx([-3 * k, k, 2 * k])
    assert g.angles is not None
    assert g.angles[k, 0] == pytest.approx(np.radians(10 * np.sin(k)))


def test_angular_velocity_columns_and_radians(tmp_path: Path) -> None:
    f = tmp_path / 'w.tsv'
    f.write_text(
        'time\tfx\tfy\tfz\twx\twy\twz\n'
        + '\n'.join(
            f'{k / 10}\t0\t1000\t-200\t0.1\t0.2\t{np.sin(2 * np.pi * k / 10)}' for k in range(11)
        )
    )
    g = read_csv(f, angle_unit='rad')
    assert g.omega is not None and g.omega[0] == pytest.approx([0.1, 0.2, 0.0])
    c = g.to_cycle(samples_per_cycle=20, cycles=1, period=None, side='right')
    assert c.omega[5, 2] == pytest.approx(1.0, abs=0.05)  # a quarter period in


def test_load_only_file_takes_motion_from_the_normalised_cycle() -> None:
    c = make_cycle('csv', csv_path=FIXTURE, csv_options={'load_unit': 'N'}, samples_per_cycle=10)
    assert c.source == 'csv' and 'normalised cycle' in c.description
    assert c.load[0] == pytest.approx([10.0, -5.0, 100.0], rel=0.05)
    assert np.abs(c.omega).max() > 0.5


@pytest.mark.parametrize(
    ('kwargs', 'match'),
    [
        ({'load_unit': '%BW'}, r'load_unit %BW needs a positive body_weight'),
        ({'load_unit': 'kN'}, r'load_unit must be "N" or "%BW"'),
        ({'angle_unit': 'grad'}, r"angle_unit must be one of \['deg', 'rad'\]"),
        ({'axes': 'x,x,y'}, r'axes must name x, y and z once each'),
        ({'columns': {'fx': 'Force'}}, r"no column 'Force' for fx"),
        ({'columns': {'torque': 'Mx'}}, r"unknown column quantity \['torque'\]"),
    ],
)
def test_bad_options_say_what(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        read_csv(FIXTURE, **kwargs)


def test_missing_file_and_time_order(tmp_path: Path) -> None:
    with pytest.raises(InputError, match='cannot read'):
        read_csv(tmp_path / 'nope.csv')
    f = tmp_path / 'back.csv'
    f.write_text('t,fx,fy,fz\n0,1,1,1\n1,1,1,1\n0.5,1,1,1\n2,1,1,1\n3,1,1,1\n')
    with pytest.raises(InputError, match='time does not increase after row 2'):
        read_csv(f)


# property-based: random lines never crash the importer; each is read or skipped by name

_cell = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**6), 10**6).map(str),
    st.text(alphabet='0123456789.eE+-naif, \t;x', max_size=12),
)
_line = st.lists(_cell, min_size=0, max_size=9).map(','.join)


@settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(lines=st.lists(_line, min_size=0, max_size=30))
def test_random_lines_are_read_or_refused_by_name(tmp_path: Path, lines: list[str]) -> None:
    f = tmp_path / 'fuzz.csv'
    f.write_text('\n'.join(['time,fx,fy,fz,wx,wy,wz', *lines]))
    try:
        gait = read_csv(f)
    except InputError as exc:
        assert str(exc).startswith(str(f))  # names the file
        return
    assert np.all(np.isfinite(gait.time)) and np.all(np.diff(gait.time) > 0)
    assert np.all(np.isfinite(gait.load))
    assert gait.omega is not None and np.all(np.isfinite(gait.omega))
    assert all(s.startswith(f'{f}:') for s in gait.skipped)  # each names its line
