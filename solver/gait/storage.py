"""Readers of OpenSim storage files (.mot, .sto): a header ending in ``endheader``, then a
row of column names and whitespace-separated numbers."""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from solver.errors import InputError


class Table(NamedTuple):
    """Columns of a storage file."""

    path: Path
    names: tuple[str, ...]
    data: NDArray[np.float64]
    """(rows, columns)."""
    in_degrees: bool

    def column(self, name: str) -> NDArray[np.float64]:
        """One column by name."""
        try:
            return self.data[:, self.names.index(name)]
        except ValueError:
            msg = f'{self.path}: no column {name!r} (has {", ".join(self.names[:8])}, ...)'
            raise InputError(msg) from None


def read_storage(path: str | Path) -> Table:
    """Read an OpenSim ``.mot`` or ``.sto`` file."""
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except OSError as exc:
        msg = f'{path}: cannot read ({exc.strerror})'
        raise InputError(msg) from None
    try:
        end = next(i for i, line in enumerate(lines) if line.strip().lower() == 'endheader')
    except StopIteration:
        msg = f'{path}: no "endheader" line; not an OpenSim storage file'
        raise InputError(msg) from None
    header = [line.strip().lower() for line in lines[:end]]
    in_degrees = 'indegrees=yes' in header
    names = tuple(lines[end + 1].split())
    rows = []
    for number, line in enumerate(lines[end + 2 :], start=end + 3):
        if not line.strip():
            continue
        try:
            values = [float(v) for v in line.split()]
        except ValueError:
            msg = f'{path}:{number}: not a row of numbers: {line[:60]!r}'
            raise InputError(msg) from None
        if len(values) != len(names):
            msg = f'{path}:{number}: {len(values)} values for {len(names)} columns'
            raise InputError(msg)
        rows.append(values)
    return Table(path, names, np.array(rows), in_degrees)
