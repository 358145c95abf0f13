"""The node's real-time factor: is it keeping up with the stream?"""

from __future__ import annotations

import math
from collections import deque

PACE_SAMPLES = 70
"""Samples the real-time factor averages over (one gait cycle at the paper's rate)."""


class Pace:
    """The node's real-time factor: its recent step time over the stream's recent sample
    period (the spacing of the stamps), each the mean of the last :data:`PACE_SAMPLES`
    solved samples; above 1 the node falls behind a live stream."""

    def __init__(self) -> None:
        self.steps: deque[float] = deque(maxlen=PACE_SAMPLES)
        self.periods: deque[float] = deque(maxlen=PACE_SAMPLES)
        self.above = False
        """Whether the factor has passed 1 and not yet fallen below 0.9 again."""

    def crossed(self, factor: float) -> bool:
        """Whether ``factor`` passes 1 now (once; again only after it has fallen below
        0.9)."""
        if factor > 1.0 and not self.above:
            self.above = True
            return True
        if factor < 0.9:
            self.above = False
        return False

    def update(self, step_s: float, period_s: float) -> float:
        """Add one solved sample (``period_s`` NaN for the first); the factor, NaN before
        a period is known."""
        self.steps.append(step_s)
        if math.isfinite(period_s) and period_s > 0:
            self.periods.append(period_s)
        if not self.periods:
            return math.nan
        return (sum(self.steps) / len(self.steps)) / (sum(self.periods) / len(self.periods))
