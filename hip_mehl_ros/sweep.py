"""``hip-mehl sweep SPEC.toml``: design and patient sweeps on Dask.

A spec names the input bags, fixed solver parameters, a full grid and/or a Latin hypercube
over any :class:`solver.Parameters` fields, the cycles per case (a number, or
``"periodic"``: the periodic state solved for by :func:`solver.periodic.periodic`, the wear
of its last 3 cycles within ``periodic_tol`` of their mean, at most ``max_cycles``) and the
output directory (relative paths are relative to the spec file)::

    name = "clearance"
    out = "../results/sweep-clearance"
    bags = ["../bags/subject01-1cycle", "../bags/iso14242-1cycle"]
    cycles = 2
    [parameters]
    n_theta = 21
    [grid]
    clearance = [80e-6, 100e-6, 120e-6, 140e-6]
    [lhs]                 # optional: samples x the ranges, seeded
    samples = 8
    seed = 1
    ranges = {cup_radius = [0.013, 0.015]}
    [run_in]              # optional: each case's run-in table and profile rate
    rests = [10, 270, 3600]
    cycles = 8
    profile = "my-week.csv"   # default: Orendurff et al. 2008

Each case runs in a Dask task (an embedded ``LocalCluster`` bound to 127.0.0.1, or the
scheduler at ``--scheduler``; the same code path) and writes its row to
``OUT/cases/<key>.json`` as it finishes; ``OUT/results.parquet`` holds every row. The key is
a hash of the case's full parameters, its bag's content, its cycles and the solver
version: a re-run skips the finished cases (a failed one is tried again).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import sys
import time
import tomllib
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, NoReturn, TextIO

import numpy as np

from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.files import write_atomically, write_text_atomically

SOLVER_VERSION = 'hip-mehl 0.1.0 sweep 2'
"""Part of every case key: change it when the solver's results change."""
SPEC_KEYS = {
    'name',
    'out',
    'bags',
    'cycles',
    'periodic_tol',
    'max_cycles',
    'parameters',
    'grid',
    'lhs',
    'run_in',
}
COLUMNS = (
    'case',
    'bag',
    'status',
    'error',
    'parameters',
    'cycles',
    'wear_per_cycle',
    'annual_rate',
    'first_cycle_rate',
    'p_max',
    'h_min',
    'full_film_fraction',
    'steps',
    'failures',
    'wall_time',
    'profile_rate',
    'run_in_table',
)
"""The results table: one row per case (and one column per swept parameter after these)."""


@dataclass(frozen=True)
class Case:
    """One case: its key, bag, full solver parameters and cycles."""

    key: str
    bag: str
    parameters: dict[str, Any]
    swept: dict[str, float]
    cycles: int | str
    periodic_tol: float
    max_cycles: int
    run_in: dict[str, Any] | None = None
    """``{'rests': [s, ...], 'cycles': K, 'profile': path or None}``: also compute the
    run-in table and the annual rate of the profile (``hip-mehl wear-rate``)."""


@dataclass(frozen=True)
class Spec:
    name: str
    path: Path
    out: Path
    cases: tuple[Case, ...]
    swept: tuple[str, ...]


def _fail(path: Path, what: str) -> NoReturn:
    msg = f'{path}: {what}'
    raise HipMehlError(msg)


def bag_hash(bag: Path) -> str:
    """sha256 of the files of a bag directory (names and contents)."""
    h = hashlib.sha256()
    for f in sorted(p for p in bag.iterdir() if p.is_file()):
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def load_spec(path: str | Path) -> Spec:
    """Read and check a spec; every case's parameters are validated here, before any runs."""
    from solver import ParameterError, Parameters

    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except OSError as exc:
        _fail(path, f'cannot read the spec ({exc.strerror})')
    except tomllib.TOMLDecodeError as exc:
        _fail(path, f'not valid TOML ({exc})')
    unknown = sorted(set(data) - SPEC_KEYS)
    if unknown:
        _fail(path, f'unknown key {unknown[0]!r} (allowed: {", ".join(sorted(SPEC_KEYS))})')
    names = {f.name for f in fields(Parameters)}
    base = dict(data.get('parameters', {}))
    grid = dict(data.get('grid', {}))
    lhs = dict(data.get('lhs', {}))
    ranges = dict(lhs.get('ranges', {}))
    for section, keys in (('parameters', base), ('grid', grid), ('lhs.ranges', ranges)):
        for k in keys:
            if k not in names:
                _fail(path, f'[{section}] {k}: not a solver parameter')
    for k, v in grid.items():
        if not isinstance(v, list) or not v:
            _fail(path, f'[grid] {k} = {v!r}: must be a non-empty list of values')
    points = [dict(zip(grid, combo, strict=True)) for combo in itertools.product(*grid.values())]
    if lhs:
        n, seed = lhs.get('samples', 0), lhs.get('seed', 0)
        if not isinstance(n, int) or n < 1 or not ranges:
            _fail(path, f'[lhs] needs samples >= 1 and ranges, got samples = {n!r}')
        for k, r in ranges.items():
            if not (isinstance(r, list) and len(r) == 2 and r[0] < r[1]):
                _fail(path, f'[lhs.ranges] {k} = {r!r}: must be [low, high] with low < high')
        from scipy.stats import qmc

        u = qmc.LatinHypercube(d=len(ranges), seed=seed).random(n)
        lo = np.array([r[0] for r in ranges.values()])
        hi = np.array([r[1] for r in ranges.values()])
        samples = [dict(zip(ranges, map(float, lo + x * (hi - lo)), strict=True)) for x in u]
        points = [{**g, **s} for g in points for s in samples]
    bags = data.get('bags')
    if not isinstance(bags, list) or not bags:
        _fail(path, 'bags: needs a non-empty list of input bags')
    bag_paths = [(path.parent / b).resolve() for b in bags]
    for b, raw in zip(bag_paths, bags, strict=True):
        if not (b / 'metadata.yaml').is_file():
            _fail(path, f'bags: {raw!r} is not a rosbag2 directory ({b})')
    cycles = data.get('cycles', 1)
    if not (cycles == 'periodic' or (isinstance(cycles, int) and cycles >= 1)):
        _fail(path, f'cycles = {cycles!r}: a number >= 1 or "periodic"')
    run_in = _run_in_spec(path, data.get('run_in'))
    tol = float(data.get('periodic_tol', 2e-3))
    most = int(data.get('max_cycles', 30))
    if not points or (len(points) == 1 and not points[0] and not base and not grid):
        _fail(path, 'the sweep is empty: give [grid] values or an [lhs]')
    cases = []
    hashes = {b: bag_hash(b) for b in bag_paths}
    for b in bag_paths:
        for point in points:
            values = {**base, **point}
            try:
                P = Parameters(**values)
            except (ParameterError, TypeError) as exc:
                _fail(path, f'case {point}: {exc}')
            full = P.to_dict()
            text = json.dumps(
                [full, hashes[b], cycles, tol, most, run_in, SOLVER_VERSION], sort_keys=True
            )
            key = hashlib.sha256(text.encode()).hexdigest()[:16]
            cases.append(
                Case(
                    key,
                    str(b),
                    full,
                    {k: float(v) for k, v in point.items()},
                    cycles,
                    tol,
                    most,
                    run_in,
                )
            )
    out = (path.parent / data.get('out', f'sweep-{path.stem}')).resolve()
    swept = tuple(dict.fromkeys([*grid, *ranges]))
    return Spec(str(data.get('name', path.stem)), path, out, tuple(cases), swept)


def _run_in_spec(path: Path, run_in: Any) -> dict[str, Any] | None:
    """The ``[run_in]`` table of a spec, checked: rests (0 and inf added), cycles, profile."""
    if run_in is None:
        return None
    from solver import ParameterError
    from solver.activity import load_profile

    rests = run_in.get('rests') if isinstance(run_in, dict) else None
    if (
        not isinstance(rests, list)
        or not rests
        or any(isinstance(r, bool) or not isinstance(r, int | float) or r < 0 for r in rests)
    ):
        _fail(path, f'[run_in] rests = {rests!r}: a non-empty list of durations >= 0 s')
    cycles = run_in.get('cycles', 8)
    if not isinstance(cycles, int) or cycles < 1:
        _fail(path, f'[run_in] cycles = {cycles!r}: a number >= 1')
    profile = run_in.get('profile')
    profile = str((path.parent / profile).resolve()) if profile else None
    try:
        load_profile(profile)
    except ParameterError as exc:
        _fail(path, f'[run_in] profile: {exc}')
    return {
        'rests': sorted({0.0, *map(float, rests), math.inf}),
        'cycles': cycles,
        'profile': profile,
    }


def _run_in(P: Any, gait: Any, spec: dict[str, Any]) -> dict[str, Any]:
    """The run-in table of a case and the annual rate of its profile."""
    from solver.activity import annual_rate, load_profile
    from solver.runin import run_in_table

    table = run_in_table(P, gait, spec['rests'], spec['cycles'])
    rate = annual_rate(table, load_profile(spec['profile']))
    return {'profile_rate': rate.rate, 'run_in_table': json.dumps(table.to_json())}


def run_case(case: Case) -> dict[str, Any]:
    """Run one case (in a Dask worker): its row of the results table."""
    from hip_mehl_ros.wear_rate import gait_of_bag
    from solver import ConvergenceError, Parameters, Solver, annual_wear_rate
    from solver.gait.cycle import BODY_WEIGHT_SUBJECT01

    start = time.perf_counter()
    P = Parameters(**case.parameters)
    gait = gait_of_bag(Path(case.bag), P, BODY_WEIGHT_SUBJECT01)
    wear: list[float] = []
    p_max, h_min, full, steps, failures = 0.0, math.inf, 0, 0, 0

    def count(results: list[Any]) -> None:
        nonlocal p_max, h_min, full, steps
        for r in results:
            steps += 1
            p_max, h_min = max(p_max, r.p_max), min(h_min, r.h_min)
            full += bool(r.full_film)

    if case.cycles == 'periodic':
        from solver.periodic import periodic

        found = periodic(
            P,
            gait,
            tol=case.periodic_tol,
            max_cycles=case.max_cycles,
            after_cycle=lambda _, results: count(results),
        )
        wear = list(found.wear)
        rate = annual_wear_rate(found.cycle_wear)
    else:
        s = Solver(P)
        for _ in range(int(case.cycles)):
            dV = 0.0
            for k in range(len(gait.load)):
                try:
                    r = s.step(load=gait.load[k], omega=gait.omega[k], dt=gait.dt)
                except ConvergenceError:
                    failures += 1
                    continue
                count([r])
                dV += r.wear_volume_increment
            wear.append(dV)
        rate = annual_wear_rate(wear[-1])
    return _row(
        case,
        'ok',
        '',
        {
            **(_run_in(P, gait, case.run_in) if case.run_in is not None else {}),
            'cycles': len(wear),
            'wear_per_cycle': wear,
            'annual_rate': rate,
            'first_cycle_rate': annual_wear_rate(wear[0]),
            'p_max': p_max,
            'h_min': h_min,
            'full_film_fraction': full / steps if steps else math.nan,
            'steps': steps,
            'failures': failures,
            'wall_time': time.perf_counter() - start,
        },
    )


def _row(case: Case, status: str, error: str, values: dict[str, Any]) -> dict[str, Any]:
    empty = {
        'cycles': 0,
        'wear_per_cycle': [],
        'annual_rate': math.nan,
        'first_cycle_rate': math.nan,
        'p_max': math.nan,
        'h_min': math.nan,
        'full_film_fraction': math.nan,
        'steps': 0,
        'failures': 0,
        'wall_time': math.nan,
        'profile_rate': math.nan,
        'run_in_table': '',
    }
    return {
        'case': case.key,
        'bag': case.bag,
        'status': status,
        'error': error,
        'parameters': json.dumps(case.parameters, sort_keys=True),
        **empty,
        **values,
        **case.swept,
    }


@contextmanager
def _client(scheduler: str | None, workers: int | None, processes: bool) -> Iterator[Any]:
    """A Dask client: of ``scheduler``, or of an embedded LocalCluster on 127.0.0.1 (its
    dashboard too)."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        with Client(scheduler) as client:
            yield client
        return
    # worker processes talk over TCP on 127.0.0.1; in-process workers over no network at all
    network = {'host': '127.0.0.1'} if processes else {}
    with (
        LocalCluster(
            n_workers=workers or os.cpu_count() or 1,
            threads_per_worker=1,
            processes=processes,
            dashboard_address='127.0.0.1:0',
            **network,
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


def run_sweep(
    spec: Spec,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: TextIO | None = sys.stderr,
    runner: Callable[[Case], dict[str, Any]] = run_case,
    processes: bool = True,
) -> list[dict[str, Any]]:
    """Run the cases of ``spec`` not yet done; returns every case's row (also in
    ``spec.out/results.parquet``)."""
    from dask.distributed import as_completed

    cases_dir = spec.out / 'cases'
    cases_dir.mkdir(parents=True, exist_ok=True)
    rows: dict[str, dict[str, Any]] = {}
    for c in spec.cases:
        f = cases_dir / f'{c.key}.json'
        if f.is_file():
            row = json.loads(f.read_text())
            if row.get('status') == 'ok':
                rows[c.key] = row
    todo = [c for c in spec.cases if c.key not in rows]
    if progress:
        print(
            f'sweep {spec.name}: {len(spec.cases)} cases, {len(rows)} done before, '
            f'{len(todo)} to run',
            file=progress,
            flush=True,
        )
    if todo:
        start, failed = time.perf_counter(), 0
        with _client(scheduler, workers, processes) as client:
            futures = {
                client.submit(runner, c, key=f'hip-mehl-case-{c.key}', pure=False, retries=1): c
                for c in todo
            }
            for k, fut in enumerate(as_completed(futures), start=1):
                c = futures[fut]
                try:
                    row = fut.result()
                except Exception as exc:
                    row = _row(c, 'failed', f'{type(exc).__name__}: {exc}', {})
                    failed += 1
                rows[c.key] = row
                write_text_atomically(cases_dir / f'{c.key}.json', json.dumps(row))
                if progress:
                    elapsed = time.perf_counter() - start
                    eta = elapsed / k * (len(todo) - k)
                    print(
                        f'[{k}/{len(todo)}] {failed} failed, {len(todo) - k} to go, '
                        f'ETA {eta:.0f} s',
                        file=progress,
                        flush=True,
                    )
    ordered = [
        rows[c.key] if c.key in rows else _row(c, 'failed', 'not run', {}) for c in spec.cases
    ]
    write_table(ordered, spec.out / 'results.parquet', spec.swept)
    return ordered


def write_table(rows: list[dict[str, Any]], path: Path, swept: tuple[str, ...]) -> None:
    """The results table as Parquet (pyarrow): :data:`COLUMNS`, then the swept parameters."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    schema = pa.schema(
        [
            ('case', pa.string()),
            ('bag', pa.string()),
            ('status', pa.string()),
            ('error', pa.string()),
            ('parameters', pa.string()),
            ('cycles', pa.int64()),
            ('wear_per_cycle', pa.list_(pa.float64())),
            ('annual_rate', pa.float64()),
            ('first_cycle_rate', pa.float64()),
            ('p_max', pa.float64()),
            ('h_min', pa.float64()),
            ('full_film_fraction', pa.float64()),
            ('steps', pa.int64()),
            ('failures', pa.int64()),
            ('wall_time', pa.float64()),
            ('profile_rate', pa.float64()),
            ('run_in_table', pa.string()),
            *[(k, pa.float64()) for k in swept],
        ]
    )
    table = pa.Table.from_pylist([{k: r.get(k) for k in schema.names} for r in rows], schema=schema)
    write_atomically(path, lambda f: pq.write_table(table, f))


def read_table(path: Path) -> list[dict[str, Any]]:
    import pyarrow.parquet as pq

    return list(pq.read_table(path).to_pylist())
