"""The local mode analysis of ``studies.smoothing`` against the textbook cases."""

from __future__ import annotations

import numpy as np
import pytest

from studies.smoothing import line_factors, smoothing_factors


def test_laplacian_gives_the_textbook_smoothing_factors() -> None:
    one = np.ones(1)
    gs, jacobi = smoothing_factors(-4 * one, one, one, one, one)
    # lexicographic Gauss-Seidel 1/2, Jacobi damped by 0.8: 3/5 (Trottenberg et al. 2001)
    assert gs[0] == pytest.approx(0.5, abs=5e-3)
    assert jacobi[0] == pytest.approx(0.6, abs=1e-12)


def test_central_convection_past_cell_peclet_two_is_not_smoothed() -> None:
    one = np.ones(1)
    for peclet, smoothed in ((0.5, True), (4.0, False)):
        # d/dx diffusion 1 and central convection: theta- 1 + Pe, theta+ 1 - Pe
        gs, _ = smoothing_factors(-4 * one, (1 + peclet) * one, (1 - peclet) * one, one, one)
        assert (gs[0] < 1) == smoothed, peclet


def test_line_gauss_seidel_on_the_laplacian_gives_the_textbook_factor() -> None:
    one = np.ones(1)
    along_phi, along_theta, alternating = line_factors(-4 * one, one, one, one, one)
    # lexicographic line Gauss-Seidel for the 5-point Laplacian: 1/sqrt(5) (Trottenberg et al.)
    assert along_phi[0] == pytest.approx(5**-0.5, abs=5e-3)
    assert along_theta[0] == pytest.approx(5**-0.5, abs=5e-3)
    assert alternating[0] < along_phi[0] ** 2 + 1e-12


def test_lines_along_a_strong_central_convection_smooth_where_points_do_not() -> None:
    one = np.ones(1)
    # central convection along theta at cell Peclet 4: point Gauss-Seidel fails (above);
    # lines along theta take the convection into the implicit part
    tm, tp = 5.0 * one, -3.0 * one
    gs, _ = smoothing_factors(-4 * one, tm, tp, one, one)
    _, along_theta, _ = line_factors(-4 * one, tm, tp, one, one)
    assert gs[0] >= 1
    assert along_theta[0] < 1
