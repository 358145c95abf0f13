"""The node's annual wear projections, from the stream as it comes.

:class:`WearProjection` is eq. (44) as the paper applies it: the wear of the last full cycle
x 1e6. :class:`WalkingProjection` is the stream's own activity profile: the wear so far over
the walking time so far, so that the run-in after each of the stream's rests counts as often
as the stream rested (``hip-mehl wear-rate`` does the same with a profile and a table).
"""

from __future__ import annotations

import math
from collections import deque
from typing import NamedTuple

from solver.wear import annual_wear_rate


class WearProjection:
    """Annual wear rate (44): the wear of the last full cycle x 1e6 cycles/year, mm^3/year;
    before one cycle has passed, the running rate scaled to one cycle."""

    def __init__(self, history: tuple[tuple[float, float], ...] = ()) -> None:
        self._history: deque[tuple[float, float]] = deque(history)

    @property
    def history(self) -> tuple[tuple[float, float], ...]:
        """(t s, wear volume m^3) kept for the projection, oldest first."""
        return tuple(self._history)

    def update(self, t: float, volume: float, period: float) -> float:
        h = self._history
        h.append((t, volume))
        while len(h) > 2 and h[1][0] <= t - period:
            h.popleft()
        t0, v0 = h[0]
        if t - t0 <= 0:
            return math.nan
        if t - t0 >= period and len(h) > 1:
            (ta, va), (tb, vb) = h[0], h[1]
            v_start = va + (vb - va) * (t - period - ta) / (tb - ta) if tb > ta else va
            return annual_wear_rate(volume - v_start)
        return annual_wear_rate((volume - v0) / (t - t0) * period)


class Activity(NamedTuple):
    """What :class:`WalkingProjection` carries (and a checkpoint keeps)."""

    walking_s: float = 0.0
    """Time walked so far, s (stillness shorter than a rest included)."""
    still_s: float = 0.0
    """The stillness that has lasted up to the last sample, s."""
    rests: int = 0
    """Rests seen so far: stillness of at least the rest duration."""


class WalkingProjection:
    """Annual wear rate of the stream as it is walked, mm^3/year: the wear so far / the time
    walked so far x cycle period x 1e6 cycles/year.

    A sample is still when its |omega| is below ``rest_omega``; stillness that lasts at least
    ``rest_min`` s is a rest and its time is not walking time (the wear of a rest is zero:
    no sliding). Shorter stillness (a turning point of the gait) is walking time.
    """

    def __init__(self, activity: Activity | None = None) -> None:
        self.activity = activity or Activity()

    def update(
        self,
        dt: float,
        omega: float,
        volume: float,
        period: float,
        rest_omega: float,
        rest_min: float,
    ) -> float:
        """Take one sample of ``dt`` s with angular speed ``omega`` rad/s, the accumulated
        wear ``volume`` m^3; return the projected rate (NaN before any walking)."""
        a = self.activity
        if omega < rest_omega:
            still = a.still_s + dt
            rests = a.rests + (a.still_s < rest_min <= still)
            a = Activity(a.walking_s, still, rests)
        else:
            pending = a.still_s if a.still_s < rest_min else 0.0
            a = Activity(a.walking_s + pending + dt, 0.0, a.rests)
        self.activity = a
        if a.walking_s <= 0:
            return math.nan
        return annual_wear_rate(volume / a.walking_s * period)
