"""The periodic state of walking, solved as a fixed point of the gait cycle."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from solver import ParameterError, Parameters, Solver
from solver.gait import cup_frame_inputs
from solver.parameters import TimeScheme
from solver.periodic import Gait, Iteration, periodic, play_cycle, settled, tail

TIGHT: dict[str, Any] = {'tol_N': 1e-4, 'tol_p': 1e-6}
"""At Table 1's tolerances the cycle map keeps a noise of its own (docs/accuracy.md)."""


def _gait(P: Parameters) -> Gait:
    N, W, dt = cup_frame_inputs(P)
    return Gait(N, W, dt, np.zeros(3))


def _wear(s: Solver, gait: Gait) -> float:
    return sum(r.wear_volume_increment for r in play_cycle(s, gait))


def test_the_mixing_finds_the_periodic_wear_of_marching_in_fewer_cycles() -> None:
    # 21 x 21: the pocket of fluid in the loaded zone relaxes over about 20 cycles of
    # marching (and the wear's feedback into the gap drifts it on by 1e-5 per cycle)
    P = Parameters(n_theta=21, n_phi=21, substeps=2, **TIGHT)
    gait = _gait(P)
    found = periodic(P, gait, tol=1e-4, max_cycles=30)
    assert found.converged
    s = Solver(P)
    marched = [_wear(s, gait) for _ in range(24)]
    assert found.cycle_wear == pytest.approx(marched[-1], rel=1e-3)
    assert found.played < 20 < len(marched)
    # the state it returns is periodic: one more cycle from it wears the same
    s.restore(found.state)
    assert _wear(s, gait) == pytest.approx(found.cycle_wear, rel=1e-3)
    # and the first cycle is the one from rest
    assert found.wear[0] == marched[0] > 2 * found.cycle_wear


def test_without_mixing_it_is_marching() -> None:
    P = Parameters(n_theta=13, n_phi=13, substeps=2)
    gait = _gait(P)
    found = periodic(P, gait, tol=1e-9, max_cycles=4, depth=0)
    s = Solver(P)
    assert list(found.wear) == [_wear(s, gait) for _ in range(4)]
    assert not found.converged and found.played == 4 and not any(found.accelerated)


@pytest.mark.parametrize('scheme', ['euler', 'bdf2'])
def test_a_saved_iteration_resumes_bit_identically(scheme: TimeScheme, tmp_path: Path) -> None:
    P = Parameters(n_theta=13, n_phi=13, substeps=2, time_scheme=scheme)
    gait = _gait(P)
    whole = periodic(P, gait, tol=1e-9, max_cycles=6)
    saved: dict[int, Path] = {}

    def save(it: Iteration, _: object) -> None:
        f = tmp_path / f'it{it.played}.npz'
        np.savez(f, **it.to_arrays())  # type: ignore[arg-type]
        saved[it.played] = f

    periodic(P, gait, tol=1e-9, max_cycles=4, after_cycle=save)
    with np.load(saved[4]) as z:
        it = Iteration.from_arrays({k: z[k] for k in z.files})
    resumed = periodic(P, gait, tol=1e-9, max_cycles=6, resume=it)
    assert resumed.wear == whole.wear
    assert resumed.residuals == whole.residuals
    assert np.array_equal(resumed.state.rho_h, whole.state.rho_h)
    assert resumed.state.time_scheme == scheme


def test_a_state_settled_by_a_looser_test_goes_on_as_if_never_stopped() -> None:
    P = Parameters(n_theta=13, n_phi=13, substeps=2, time_scheme='bdf2')
    gait = _gait(P)
    last: list[Iteration] = []
    loose = periodic(P, gait, tol=0.01, max_cycles=16, after_cycle=lambda it, _: last.append(it))
    assert loose.converged and loose.played < 16
    whole = periodic(P, gait, tol=1e-9, max_cycles=loose.played + 2)
    resumed = periodic(P, gait, tol=1e-9, max_cycles=loose.played + 2, resume=last[-1])
    assert not resumed.converged and resumed.wear == whole.wear
    assert resumed.wear[-1] != resumed.wear[-2]  # played on, not the last cycle again


def test_settled_asks_the_whole_window_and_the_trend() -> None:
    flat = [5.0, *(1.0 + 3e-4 * np.sin(2.1 * k) for k in range(10))]
    assert settled(flat, 3, 1e-3)
    assert not settled([*flat[:-1], 0.99], 3, 1e-3)
    assert not settled(flat[:7], 3, 1e-3)  # too few cycles to see a trend
    assert not settled([5.0, 1.0, 1.0], 3, 1e-3)  # the first cycle is not in a window
    # a steady drift of 0.04 % a cycle: each window spans less than 1e-3, but it does not
    # decelerate
    assert not settled([5.0, *(1.0 - 4e-4 * k for k in range(10))], 3, 1e-3)
    # a drift of 0.3 % a cycle that pauses for the last window: the two windows before it
    # show it was not decelerating
    paused = [5.0, *(1.03 - 3e-3 * k for k in range(7)), 1.0115, 1.0112, 1.011]
    assert not settled(paused, 3, 3e-3)


def test_the_tail_of_a_geometric_approach_is_what_is_left_of_it() -> None:
    wear = [5.0, *(1.0 + 0.1 * 0.7**k for k in range(12))]
    assert tail(wear, 3) == pytest.approx(1.0 - wear[-1], rel=1e-9)
    assert settled(wear, 3, 1e-2)
    assert not settled(wear, 3, 1e-3)  # 2e-3 still to come
    assert tail([5.0, *(1.0 - 0.01 * k for k in range(10))], 3) == -np.inf  # not decelerating
    assert tail([5.0, *(1.0 + 0.01 * (-1) ** k for k in range(10))], 3) == 0.0  # noise
    assert tail([5.0, 1.0, 0.9, 0.8], 3) == np.inf  # too few cycles


@pytest.mark.parametrize(
    ('changes', 'match'),
    [
        ({'max_cycles': 0}, 'max_cycles = 0'),
        ({'depth': -1}, 'depth = -1'),
        ({'window': 1}, 'window = 1'),
        ({'tol': 0.0}, 'tol = 0.0'),
    ],
)
def test_bad_settings_are_refused_by_name(changes: dict[str, float], match: str) -> None:
    P = Parameters(n_theta=13, n_phi=13)
    with pytest.raises(ParameterError, match=match):
        periodic(P, _gait(P), **changes)  # type: ignore[arg-type]


def test_a_mixed_cavity_keeps_its_content_and_does_not_decide_the_metric() -> None:
    """Under the mass-conserving condition a cavity's content rho h (1 - r) is far below a
    film of Delta_b: the mixing's projection keeps it (a floor would add fluid at every
    mixed cycle), and the metric counts it as that film's; the paper's condition keeps its
    floor."""
    from solver.periodic import metric, unknowns, with_unknowns

    P = Parameters(n_theta=13, n_phi=13, cavitation='jfo')
    N, W, dt = cup_frame_inputs(P)
    s = Solver(P)
    for k in range(3):
        s.step(load=N[k], omega=W[k], dt=dt)
    state = s.state
    floor = P.rho_0 * P.boundary_layer
    deep = state.rho_h < floor
    assert np.any(deep)  # a cavity holding less than a film of Delta_b, from the first samples
    mixed = with_unknowns(state, unknowns(state), P)
    assert np.allclose(mixed.rho_h, state.rho_h, rtol=1e-12, atol=0.0)
    # halving the contents there does not move the metric
    from dataclasses import replace

    emptier = replace(state, rho_h=np.where(deep, 0.5 * state.rho_h, state.rho_h))
    assert np.array_equal(metric(state, P), metric(emptier, P))
    paper = Parameters(n_theta=13, n_phi=13)
    low = with_unknowns(state, unknowns(state), paper)
    assert np.min(low.rho_h) == pytest.approx(floor)


def test_a_cup_of_fixed_shape_keeps_its_depth_and_settles_from_its_state_at_once() -> None:
    P = Parameters(n_theta=13, n_phi=13, substeps=2, cavitation='jfo', **TIGHT)
    gait = _gait(P)
    worn = periodic(P, gait, tol=1e-3)
    held = periodic(P, gait, tol=1e-3, frozen_wear=True)
    assert np.all(held.state.wear_depth == 0.0) and np.any(worn.state.wear_depth > 0)
    # at Table 1's wear factor a cycle's feedback into the gap is far below the tolerance
    assert held.cycle_wear == pytest.approx(worn.cycle_wear, rel=1e-3)
    # from its own periodic state, the spread and the residual settle it without a trend
    again = periodic(P, gait, tol=1e-3, frozen_wear=True, start=held.state, trend=False)
    assert again.converged and again.played <= 5 < held.played
    assert again.cycle_wear == pytest.approx(held.cycle_wear, rel=1e-3)
