"""Case runners for the sweep tests (importable by Dask worker processes)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from hip_mehl_ros.analysis.sweep import run_case
from hip_mehl_ros.analysis.sweep_spec import Case

MARKER = 'HIP_MEHL_TEST_KILL_MARKER'


def kill_worker_once(case: Case) -> dict[str, Any]:
    """End the worker process the first time the case of the smallest clearance runs."""
    marker = Path(os.environ[MARKER])
    if case.swept.get('clearance') == 80e-6 and not marker.exists():
        marker.write_text(case.key)
        os._exit(1)
    return run_case(case)


def fail_smallest(case: Case) -> dict[str, Any]:
    if case.swept.get('clearance') == 80e-6:
        msg = 'this case fails on purpose'
        raise RuntimeError(msg)
    return run_case(case)


def never(case: Case) -> dict[str, Any]:
    msg = f'case {case.key} ran, but it was finished before'
    raise AssertionError(msg)
