"""Activity profiles and the annual wear rate they give with a run-in table.

A profile says how people walk: how many gait cycles a bout of walking has and how long the
rest before it lasts. Walking is a renewal process of (rest, bout) pairs, so the wear per
walked cycle is E[wear of a bout] / E[cycles of a bout], and the annual rate is that times
the cycles walked in a year (eq. (44) takes 1e6).

Two forms of profile:

- **binned** (TOML, the default :data:`DEFAULT_PROFILE`): marginal distributions of bout
  length and rest duration, each bin with its edges, a representative value and a
  probability; bouts and rests independent. The profile spread is the range of rates with
  every bout bin at its lower or upper edge and every rest bin at its lower or upper edge
  (four combinations).
- **observed** (CSV with columns ``cycles,rest_s``, one row per bout and the rest before
  it, e.g. from accelerometry): the empirical joint distribution; the spread is a bootstrap
  over the bouts (5th-95th percentile).
"""

from __future__ import annotations

import csv
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from solver.errors import ParameterError
from solver.runin import RunInTable
from solver.wear import CYCLES_PER_YEAR

Array = NDArray[np.float64]

DEFAULT_PROFILE = Path(__file__).parent / 'profiles' / 'orendurff2008.toml'
BOOTSTRAP_SAMPLES = 1000
BOOTSTRAP_SEED = 20081077


class Bin(NamedTuple):
    """One bin of a binned profile: representative value, edges, probability."""

    value: float
    lo: float
    hi: float
    probability: float


@dataclass(frozen=True)
class Profile:
    """How a person walks: bouts (gait cycles) and the rests before them (s)."""

    name: str
    source: str
    bouts: tuple[Bin, ...] = ()
    rests: tuple[Bin, ...] = ()
    observed: Array | None = None
    """(n, 2) observed (cycles, rest_s) pairs; then ``bouts`` and ``rests`` are empty."""

    def joint(self, bout: str = 'value', rest: str = 'value') -> tuple[Array, Array, Array]:
        """(cycles, rest_s, probability) of every (bout, rest) combination, each (m,);
        ``bout`` and ``rest`` = 'value', 'lo' or 'hi' pick where each bin sits."""
        if self.observed is not None:
            n = len(self.observed)
            return self.observed[:, 0], self.observed[:, 1], np.full(n, 1.0 / n)
        c = np.array([getattr(b, bout) for b in self.bouts])
        r = np.array([getattr(b, rest) for b in self.rests])
        pc = np.array([b.probability for b in self.bouts])
        pr = np.array([b.probability for b in self.rests])
        C, R = np.meshgrid(c, r, indexing='ij')
        return C.ravel(), R.ravel(), np.outer(pc, pr).ravel()

    def rests_needed(self) -> list[float]:
        """Every rest duration the rate evaluates (values and edges), s."""
        if self.observed is not None:
            return sorted({float(r) for r in self.observed[:, 1]})
        return sorted({float(x) for b in self.rests for x in (b.value, b.lo, b.hi)})

    def longest_bout(self) -> float:
        """The most cycles of any bout the rate evaluates."""
        if self.observed is not None:
            return float(self.observed[:, 0].max())
        return max(b.hi for b in self.bouts)


class AnnualRate(NamedTuple):
    """Annual wear rates, mm^3/year, and what they rest on."""

    rate: float
    """From the profile: cycles/year x E[bout wear] / E[bout cycles]."""
    run_in: float
    """The part of ``rate`` above continuous walking: the cycles after each rest."""
    steady: float
    """The part of ``rate`` of continuous walking (= ``continuous``)."""
    paper_rule: float
    """The first cycle from rest (the drained joint) x cycles/year: eq. (44) as the paper
    applies it."""
    continuous: float
    """The periodic cycle of continuous walking x cycles/year."""
    spread: tuple[float, float]
    """The range of ``rate`` over the profile's uncertainty (bin edges, or bootstrap)."""
    mean_bout_cycles: float
    mean_rest_s: float
    extrapolated: float
    """The share of ``rate``'s wear from cycles past the table's last (its geometric tail)."""
    cycles_per_year: float


def _rate(table: RunInTable, c: Array, r: Array, p: Array, n_year: float) -> float:
    wear = np.array([table.bout_wear(float(ri), float(ci)) for ci, ri in zip(c, r, strict=True)])
    return n_year * float(p @ wear) / float(p @ c) * 1e9


def annual_rate(
    table: RunInTable, profile: Profile, cycles_per_year: float = CYCLES_PER_YEAR
) -> AnnualRate:
    """The annual wear rate of ``profile`` walked with ``table``'s run-in, mm^3/year."""
    if not (cycles_per_year > 0 and math.isfinite(cycles_per_year)):
        msg = f'cycles per year = {cycles_per_year!r}: must be a positive number'
        raise ParameterError(msg)
    c, r, p = profile.joint()
    rate = _rate(table, c, r, p, cycles_per_year)
    if profile.observed is None:
        edges = [
            _rate(table, *profile.joint(b, e), cycles_per_year)
            for b in ('lo', 'hi')
            for e in ('lo', 'hi')
        ]
        spread = (min(edges), max(edges))
    else:
        rng = np.random.default_rng(BOOTSTRAP_SEED)
        n = len(c)
        boot = [
            _rate(table, c[k], r[k], p[k], cycles_per_year)
            for k in (rng.integers(0, n, n) for _ in range(BOOTSTRAP_SAMPLES))
        ]
        lo, hi = np.percentile(boot, [5, 95])
        spread = (float(lo), float(hi))
    tail = np.array(
        [table.extrapolated_share(float(ri), float(ci)) for ci, ri in zip(c, r, strict=True)]
    )
    bout = np.array([table.bout_wear(float(ri), float(ci)) for ci, ri in zip(c, r, strict=True)])
    continuous = cycles_per_year * table.periodic * 1e9
    first = table.at(math.inf)[0] if np.isinf(table.rests).any() else math.nan
    return AnnualRate(
        rate=rate,
        run_in=rate - continuous,
        steady=continuous,
        paper_rule=cycles_per_year * float(first) * 1e9,
        continuous=continuous,
        spread=spread,
        mean_bout_cycles=float(p @ c),
        mean_rest_s=float(p @ r),
        extrapolated=float(p @ (tail * bout)) / float(p @ bout) if float(p @ bout) else 0.0,
        cycles_per_year=cycles_per_year,
    )


# --- reading profiles ---------------------------------------------------------------------


def load_profile(path: str | Path | None = None) -> Profile:
    """A profile from a ``.toml`` (binned) or ``.csv`` (observed) file; the default
    (:data:`DEFAULT_PROFILE`) when ``path`` is None."""
    path = Path(path) if path is not None else DEFAULT_PROFILE
    try:
        text = path.read_text()
    except OSError as exc:
        msg = f'{path}: cannot read the profile ({exc.strerror})'
        raise ParameterError(msg) from None
    if path.suffix.lower() == '.csv':
        return _observed(path, text)
    if path.suffix.lower() == '.toml':
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            msg = f'{path}: not valid TOML ({exc})'
            raise ParameterError(msg) from None
        return _binned(path, data)
    msg = f'{path}: a profile is a .toml (binned) or .csv (observed bouts) file'
    raise ParameterError(msg)


def _number(where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        msg = f'{where} = {value!r}: must be a finite number'
        raise ParameterError(msg)
    return float(value)


def _bins(path: Path, data: dict[str, Any], key: str, unit: str, least: float) -> tuple[Bin, ...]:
    items = data.get(key)
    if not isinstance(items, list) or not items:
        msg = f'{path}: no [[{key}]] bins (the profile needs at least one)'
        raise ParameterError(msg)
    out = []
    for i, item in enumerate(items):
        where = f'{path}: {key}[{i}]'
        edges = item.get(unit) if isinstance(item, dict) else None
        if not isinstance(edges, list) or len(edges) != 2:
            msg = f'{where}.{unit} = {edges!r}: must be [low, high]'
            raise ParameterError(msg)
        lo, hi = (_number(f'{where}.{unit}', e) for e in edges)
        value = _number(f'{where}.value', item.get('value', math.sqrt(max(lo, 1e-300) * hi)))
        p = _number(f'{where}.probability', item.get('probability'))
        if lo < least or not lo <= value <= hi:
            msg = f'{where}: need {least:g} <= low <= value <= high, got {lo:g}, {value:g}, {hi:g}'
            raise ParameterError(msg)
        if not 0 <= p <= 1:
            msg = f'{where}.probability = {p!r}: must be in [0, 1]'
            raise ParameterError(msg)
        out.append(Bin(value, lo, hi, p))
    total = sum(b.probability for b in out)
    if abs(total - 1.0) > 1e-6:
        msg = f'{path}: the probabilities of [[{key}]] sum to {total:.6g}, must sum to 1'
        raise ParameterError(msg)
    return tuple(out)


def _binned(path: Path, data: dict[str, Any]) -> Profile:
    return Profile(
        name=str(data.get('name', path.stem)),
        source=str(data.get('source', str(path))),
        bouts=_bins(path, data, 'bout', 'cycles', least=1.0),
        rests=_bins(path, data, 'rest', 'seconds', least=0.0),
    )


def _observed(path: Path, text: str) -> Profile:
    rows = list(csv.DictReader(line for line in text.splitlines() if not line.startswith('#')))
    if not rows:
        msg = f'{path}: no bouts (a profile CSV has a header cycles,rest_s and one row per bout)'
        raise ParameterError(msg)
    missing = {'cycles', 'rest_s'} - set(rows[0])
    if missing:
        msg = f'{path}: no column {sorted(missing)[0]!r} (need cycles,rest_s)'
        raise ParameterError(msg)
    out = np.empty((len(rows), 2))
    for i, row in enumerate(rows, start=2):
        for j, (name, least) in enumerate((('cycles', 1.0), ('rest_s', 0.0))):
            try:
                v = float(row[name])
            except (TypeError, ValueError):
                v = math.nan
            if not math.isfinite(v) or v < least:
                msg = f'{path}: line {i}: {name} = {row[name]!r}, must be a number >= {least:g}'
                raise ParameterError(msg)
            out[i - 2, j] = v
    return Profile(name=path.stem, source=str(path), observed=out)
