"""The two cavitation conditions over cycles of walking from rest (coarse grid)."""

from __future__ import annotations

from studies.cavitation_fields import walk

COARSE = {'n_theta': 13, 'n_phi': 13, 'grid_grading': 1.0}


def test_walking_rebuilds_a_film_under_the_paper_condition_and_not_under_the_mass_balance() -> None:
    paper, _, none, _ = walk('reynolds', 3, **COARSE)
    jfo, _, cavity, grid = walk('jfo', 3, **COARSE)
    assert paper[2] < 0.8 * paper[0]  # the refill of (38) rebuilds a film: less wear
    assert jfo[2] > 0.95 * jfo[0]  # a film that only flow can refill does not come back
    assert jfo[0] > paper[0]
    assert all(c.size == 0 for c in none)
    assert len(cavity) == 70 and cavity[-1].shape == grid.shape
    assert max(float(c.max()) for c in cavity) > 0.5  # cavities open
