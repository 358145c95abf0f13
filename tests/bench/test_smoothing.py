"""The local mode analysis of ``bench.smoothing`` against the textbook cases."""

from __future__ import annotations

import numpy as np
import pytest

from bench.smoothing import smoothing_factors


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
