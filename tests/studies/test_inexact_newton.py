"""Newton on the unprojected iterate of ``studies.inexact_newton``: the same answers as (38)."""

from __future__ import annotations

import numpy as np
import pytest

from studies.gait_steps import gait_steps
from studies.inexact_newton import Method, Run, extended_residual, play, unprojected

STEPS = 25


@pytest.fixture(scope='module')
def default() -> Run:
    return play(21, STEPS)


def _differences(r: Run, default: Run) -> tuple[float, float, float]:
    dn = np.linalg.norm(r.eccentricity - default.eccentricity, axis=1)
    dn = dn / np.linalg.norm(default.eccentricity, axis=1)
    dp = np.abs(r.p_max / default.p_max - 1.0)
    return float(dn.max()), float(dp.max()), abs(r.wear / default.wear - 1.0)


def test_the_answer_of_38_is_a_root_of_the_extended_residual() -> None:
    for _, _, prob, r in gait_steps(21, [20, 40]):
        p = r.pressure
        st = prob.evaluate(p, r.eccentricity)
        x = p[1:-1, 1:-1].ravel()
        q = unprojected(prob, p, st)
        R, J = prob.residual(p, st), prob.jacobian(p, st)
        scale = abs(J) @ np.maximum(np.abs(q), 1.0)  # |J| |q| per row
        G = extended_residual(R, J, q)
        assert np.sum(q < 0) > 50  # a cavitated zone, where q carries what p does not
        # max(q, 0) is the answer to the loop's tolerance where there is film (in contact
        # the fluid pressure is weakly determined: p_t is fixed by the gap, and the loop
        # stops on p_t), and G vanishes there ...
        film = st.film[1:-1, 1:-1].ravel()
        assert np.max(np.abs(np.maximum(q, 0.0) - x)[film]) < 1e-3 * np.max(x)
        assert np.max((np.abs(G) / scale)[film]) < 1e-2
        # ... while the Reynolds residual itself does not, next to the cavitation
        assert np.max(np.abs(R[x > 0]) / scale[x > 0]) > 0.1


def test_newton_on_q_tolerates_the_solve_errors_that_the_projected_loop_does_not(
    default: Run,
) -> None:
    on_q = play(21, STEPS, method=Method.parse('lu+error=1e-2'))
    projected = play(21, STEPS, method=Method.parse('projected+error=1e-2'))
    # measured 9.4 against 35.6 updates per step (exact solves: 6.2)
    assert on_q.updates < 0.5 * projected.updates
    assert default.updates < on_q.updates


def test_multigrid_newton_gives_the_default_answers_without_a_factorisation(
    default: Run,
) -> None:
    r = play(21, STEPS, method=Method.parse('multigrid'))
    assert r.factorizations == 0
    assert r.counts.fallbacks == 0
    assert r.counts.iterations < 4 * r.counts.solves  # measured 2.4 per solve
    dn, dp, wear = _differences(r, default)
    # the fast-solver targets' bounds are 1e-3, 1 % and 1 %; measured 6e-6, 3e-6 and 8e-6
    assert dn < 1e-4
    assert dp < 1e-3
    assert wear < 1e-3


def test_an_unknown_method_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown method 'cholesky'"):
        Method.parse('cholesky')
    assert Method.parse('projected+error=1e-3') == Method('lu', keep_negative=False, error=1e-3)
