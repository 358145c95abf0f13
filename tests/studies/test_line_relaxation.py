"""The relaxations of ``studies.line_relaxation`` on model operators with known behaviour."""

from __future__ import annotations

from studies.line_relaxation import residual_factors
from tests.studies.model_operators import grid_operator


def test_on_the_laplacian_every_smoother_damps_and_lines_damp_more() -> None:
    A, i, j = grid_operator(31, 1.0, 1.0)
    f = residual_factors(A, i, j)
    assert all(f[k][0] < 1.0 for k in f)
    assert f['phi'][0] < f['point'][0] and f['theta'][0] < f['point'][0]
    assert f['alternating'][0] < f['phi'][0]


def test_strong_central_convection_is_smoothed_only_by_lines_along_it() -> None:
    # convection along theta at cell Peclet 4 everywhere (in the loaded zone of the gait it
    # reaches that at some nodes, studies.smoothing), swept with and against it
    for east, west in ((-3.0, 5.0), (5.0, -3.0)):
        A, i, j = grid_operator(31, east, west)
        f = residual_factors(A, i, j)
        assert f['theta'][0] < 0.5, (east, west)
        assert f['point'][0] > 1.0 and f['phi'][0] > 1.0
        # unlike the local mode analysis, which multiplies the two sweeps' factors mode by
        # mode, the error that the sweep across the convection grows is not undone
        assert f['alternating'][0] > 1.0
