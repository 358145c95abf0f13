"""Where the mass-conserving condition adds its wear: under a load that turns, not under one
that keeps its direction (coarse grid)."""

from __future__ import annotations

import numpy as np

from studies.cavitation_phases import first_cycle, load_turn

STANCE = slice(0, 40)


def _stance_ratio(source: str) -> float:
    paper, mass = (first_cycle(source, c, 21) for c in ('reynolds', 'jfo'))
    return sum(x.wear for x in mass[STANCE]) / sum(x.wear for x in paper[STANCE])


def test_the_stance_wears_more_under_the_mass_balance_only_where_the_load_turns() -> None:
    assert np.max(load_turn('iso')[1]) < 1e-3  # the ISO load keeps its direction
    assert np.max(load_turn('subject01')[1][STANCE]) > 30.0
    assert abs(_stance_ratio('iso') - 1.0) < 0.03
    assert _stance_ratio('subject01') > 1.2
