"""Periodic smoothing, resampling and differentiation of one gait cycle by Fourier series.

Differentiating 60 Hz marker-derived angles by finite differences amplifies noise; a
truncated Fourier series of the cycle is smooth, periodic by construction, and has an exact
derivative.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

Array = NDArray[np.float64]


@dataclass(frozen=True)
class PeriodicSignal:
    """Truncated Fourier series ``y(t) = sum_k c_k exp(2 pi i k (t - t0) / T)``.

    Attributes
    ----------
    t0, period : float
        Start of the cycle and its period, s.
    coefficients : (n_harmonics + 1, channels) complex array
    """

    t0: float
    period: float
    coefficients: NDArray[np.complex128]

    @classmethod
    def fit(
        cls, t: ArrayLike, y: ArrayLike, period: float | None = None, harmonics: int = 12
    ) -> PeriodicSignal:
        """Fit one cycle of samples ``y`` (n,) or (n, channels) at times ``t`` (n,).

        The samples span one cycle from ``t[0]`` to ``t[0] + period`` (the last sample may
        sit at the period's end). The small mismatch between the two ends that real data
        have is removed by a linear trend before the fit, so the series is periodic.
        """
        t = np.asarray(t, dtype=float)
        Y = np.asarray(y, dtype=float)
        Y2 = Y[:, None] if Y.ndim == 1 else Y
        T = float(period if period is not None else t[-1] - t[0])
        s = (t - t[0]) / T
        # value at the cycle's end, by interpolation if the data run past it
        end = np.array([np.interp(1.0, s, Y2[:, c]) for c in range(Y2.shape[1])])
        Yd = Y2 - np.outer(s, end - Y2[0])
        m = max(4 * harmonics + 2, 256)
        grid = np.arange(m) / m
        # cubic resampling onto a uniform grid over one period (linear interpolation would
        # clip peaks of coarsely sampled data)
        U = CubicSpline(s, Yd, axis=0)(grid)
        C = np.fft.rfft(U, axis=0)[: harmonics + 1] / m
        C[1:] *= 2.0
        return cls(float(t[0]), T, C)

    def _phase(self, t: ArrayLike) -> Array:
        return 2.0 * np.pi * (np.asarray(t, dtype=float) - self.t0) / self.period

    def __call__(self, t: ArrayLike, derivative: int = 0) -> Array:
        """Value (``derivative=0``) or time derivative (1, 2) at times ``t``, (n, channels)."""
        k = np.arange(self.coefficients.shape[0])
        E = np.exp(1j * np.outer(self._phase(t), k))
        factor = (2j * np.pi * k / self.period) ** derivative
        return np.real(E @ (self.coefficients * factor[:, None]))
