"""A solver state carried from one grid to another (grid sequencing).

The periodic state of a fine grid is found in fewer cycles when its iteration starts from
the periodic state of a coarser grid instead of from rest: the fluid's slow mode, which
marching from rest has to wait out, is then already close to its fixed point. The fixed
point itself does not depend on the start (:func:`solver.periodic.periodic` settles on the
cycle map of the target grid), so a transferred start changes how many cycles are played,
not the answer.

The nodal fields are interpolated bilinearly in (theta, phi), rho h as log rho h (so that
the thin film of the loaded zone is interpolated in relative terms and stays positive), the
pressure clipped at 0. Both grids have their rim nodes at 0 and pi, so the rim values carry
over exactly. The factorised Jacobian belongs to its grid and is dropped (the first update on
the target grid factorises afresh), and so is the cycle predictor's memory (it fills again
over a cycle).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import RegularGridInterpolator

from solver import predictor
from solver.errors import ParameterError
from solver.grid import Grid
from solver.state import SolverState

Array = NDArray[np.float64]

FIELDS = (
    'pressure',
    'pressure_rate',
    'rho_h',
    'wear_depth',
    'rho_h_before',
    'wear_rate',
    'cavity',
)
"""The (n_theta, n_phi) fields of :class:`SolverState` (``cavity`` under the
mass-conserving condition only); the rest of the state (n, its rate and level before, the
last sample, the step counters) does not depend on the grid."""


def interpolate(F: Array, source: Grid, target: Grid) -> Array:
    """Bilinear interpolation of a nodal field.

    Parameters
    ----------
    F : (n_theta, n_phi) array
        Values at the nodes of ``source``.
    source, target : Grid

    Returns
    -------
    (target.n_theta, target.n_phi) array
    """
    if F.shape != source.shape:
        msg = f'a field of shape {F.shape} is not on the source grid {source.shape}'
        raise ParameterError(msg)
    f = RegularGridInterpolator((source.theta, source.phi), F, method='linear')
    T, P = np.meshgrid(target.theta, target.phi, indexing='ij')
    # the end nodes are 0 and pi on both grids; clip the rounding of the meshgrid
    pts = np.stack([np.clip(T, 0.0, np.pi), np.clip(P, 0.0, np.pi)], axis=-1)
    out: Array = f(pts)
    return out


def transfer(state: SolverState, source: Grid, target: Grid) -> SolverState:
    """``state`` of a solver on ``source`` as a state on ``target``.

    Parameters
    ----------
    state : SolverState
        A state whose fields are on ``source``.
    source, target : Grid

    Returns
    -------
    SolverState
        The fields of :data:`FIELDS` interpolated onto ``target`` (empty ones stay empty),
        the cycle predictor's memory emptied, everything else as it was. On its own grid
        the fields and the memory are kept unchanged.
    """
    out: dict[str, Any] = {}
    same = np.array_equal(source.theta, target.theta) and np.array_equal(source.phi, target.phi)
    for name in FIELDS:
        F = getattr(state, name)
        if F.size == 0 or same:
            out[name] = F.copy()
        elif name.startswith('rho_h'):
            out[name] = np.exp(interpolate(np.log(F), source, target))
        elif name == 'pressure':
            out[name] = np.maximum(interpolate(F, source, target), 0.0)
        elif name == 'cavity':
            out[name] = np.clip(interpolate(F, source, target), 0.0, 1.0)
        else:
            out[name] = interpolate(F, source, target)
    moved = replace(state, **out)
    return moved if same else predictor.with_memory(moved, predictor.empty(target.shape))
