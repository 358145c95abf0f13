"""``hip-mehl report``: every figure and the HTML page from a results bag (here one on a
graded grid, replayed end to end), and clear errors for what is not a results bag."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from hip_mehl_ros import bags
from hip_mehl_ros.cli import main
from hip_mehl_ros.replay import replay
from hip_mehl_ros.report import FIGURES, report
from solver import Parameters, Solver
from solver.gait import make_cycle


@pytest.fixture(scope='module')
def graded_results(tmp_path_factory: pytest.TempPathFactory) -> Path:
    short = make_cycle('opensim-subject01', samples_per_cycle=70).samples(slice(6))
    bag = bags.write_input_bag(short, tmp_path_factory.mktemp('bags') / 'short')
    out = tmp_path_factory.mktemp('results') / 'graded'
    overrides = {'n_theta': 13, 'n_phi': 15, 'grid_grading': 3.0}
    summary = replay(bag, out=out, overrides=overrides, progress=None)
    assert summary.steps == 6 and summary.failed == 0
    assert summary.grid.startswith('13 x 15 graded 3')
    return out


def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b'\x89PNG\r\n\x1a\n'
    w, h = struct.unpack('>II', head[16:24])
    return int(w), int(h)


def test_the_report_writes_every_figure_and_the_page_shows_them(
    graded_results: Path, tmp_path: Path
) -> None:
    page = report(graded_results, tmp_path / 'report')
    text = page.read_text()
    for name in FIGURES:
        w, h = _png_size(tmp_path / 'report' / f'{name}.png')
        assert w >= 500 and h >= 400, name
        assert f'src="{name}.png"' in text
    assert 'grid_grading' in text and 'highest p_max' in text


def test_a_graded_run_exports_its_true_node_angles(graded_results: Path) -> None:
    d = bags.read_results(graded_results, fields=True)
    g = Solver(Parameters(n_theta=13, n_phi=15, grid_grading=3.0)).grid
    assert np.array_equal(d['theta'], g.theta) and np.array_equal(d['phi'], g.phi)


def test_bad_input_is_named_without_a_traceback(
    graded_results: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    inputs_only = bags.write_input_bag(
        make_cycle('iso14242', samples_per_cycle=10), tmp_path / 'inputs'
    )
    assert main(['report', str(inputs_only)]) == 2
    assert 'no /mehl/state topic; not a hip-mehl results bag' in capsys.readouterr().err
    assert main(['report', str(tmp_path / 'missing')]) == 2
    assert 'missing' in capsys.readouterr().err


def test_study_clearance_prints_the_trends_and_writes_figs_21_22(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(['study', 'clearance', '--grid', '21', '--steps', '5', '--out', str(tmp_path)]) == 0
    out = capsys.readouterr().out
    rows = [line.split('|')[1:-1] for line in out.splitlines() if line.startswith('| ')][1:]
    c = [float(r[0]) for r in rows]
    p_max = [float(r[1]) for r in rows]
    N_x = [float(r[2]) for r in rows]
    assert c == [80.0, 100.0, 120.0, 140.0]
    assert np.all(np.diff(p_max) > 0) and np.all(np.diff(N_x) < 0)  # the paper's trends
    for name in ('clearance_profiles.png', 'clearance_loads.png'):
        assert _png_size(tmp_path / name)[0] >= 500
    assert main(['study', 'clearance', '--grid', '20']) == 2
    assert 'need an odd grid' in capsys.readouterr().err
