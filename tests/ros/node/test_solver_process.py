"""The solver in a child process: the same answers as in this one, errors as raised there,
and a child that dies costs one sample, not the state."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.node.solver_process import SolverProcess
from solver import ParameterError, Parameters, Solver, SolverState

P = Parameters(n_theta=9, n_phi=9, substeps=2)
LOAD = np.array([100.0, 1500.0, -400.0])
OMEGA = np.array([0.2, -0.3, 1.5])


def _inputs(k: int) -> dict[str, Any]:
    """The k-th sample of a made-up stream: a load that swings, 10 ms apart."""
    return {'load': LOAD * (1.0 + 0.3 * np.sin(k)), 'omega': OMEGA, 'dt': 0.01}


def _same(a: SolverState, b: SolverState) -> None:
    for name, x in a.to_arrays().items():
        np.testing.assert_array_equal(x, b.to_arrays()[name], err_msg=name)


@pytest.fixture
def child() -> Iterator[SolverProcess]:
    s = SolverProcess(P)
    try:
        yield s
    finally:
        s.close()


def test_the_child_answers_as_the_solver_here(child: SolverProcess) -> None:
    here = Solver(P)
    _same(child.state, here.state)
    for k in range(4):
        r, r_here = child.step(**_inputs(k)), here.step(**_inputs(k))
        np.testing.assert_array_equal(r.total_pressure, r_here.total_pressure)
        assert r.wear_volume == r_here.wear_volume and r.iterations == r_here.iterations
    _same(child.state, here.state)
    np.testing.assert_array_equal(child.grid.theta, here.grid.theta)


CYCLE = Parameters(n_theta=11, n_phi=11, substeps=2, predictor='cycle', tol_N=1e-3)
"""A coarse grid with the cycle predictor, for a gait of 25 samples 0.04 s apart."""


def _gait() -> tuple[np.ndarray, np.ndarray]:
    """The loads and angular velocities of the :data:`CYCLE` gait's 25 samples."""
    from solver.gait import cup_frame_inputs

    N, W, _ = cup_frame_inputs(CYCLE, samples_per_cycle=25)
    return N, W


def test_a_step_that_empties_the_memory_empties_the_parents_copy() -> None:
    # a forward step (the eccentricity given) keeps no memory: the parent's state loses it
    # too, and the steps after it refill both alike
    N, W = _gait()
    here, child = Solver(CYCLE), SolverProcess(CYCLE)
    try:
        for k in range(30):
            for s in (child, here):
                s.step(load=N[k % 25], omega=W[k % 25], dt=0.04)
        assert here.state.memory_t.size > 0
        n = here.state.eccentricity
        for s in (child, here):
            s.step(eccentricity=n, omega=W[5], dt=0.04)
        assert here.state.memory_t.size == 0
        _same(child.state, here.state)
        for k in range(30, 36):
            for s in (child, here):
                s.step(load=N[k % 25], omega=W[k % 25], dt=0.04)
        assert here.state.memory_t.size > 0
        _same(child.state, here.state)
    finally:
        child.close()


def test_with_the_cycle_predictor_the_memory_comes_back_by_its_new_entries() -> None:
    # a gait of 25 samples 0.04 s apart, three times: the memory (2 s) fills, matches and
    # drops its oldest entries; the parent's state is the solver's own to the bit
    N, W = _gait()
    here, child = Solver(CYCLE), SolverProcess(CYCLE)
    try:
        for k in range(75):
            r, r_here = (s.step(load=N[k % 25], omega=W[k % 25], dt=0.04) for s in (child, here))
            assert r.iterations == r_here.iterations
        assert 0 < here.state.memory_t.size < 2 * 75
        _same(child.state, here.state)
        # a new child from the parent's state goes on as the solver does
        child.close()
        again = SolverProcess(CYCLE)
        again.restore(child.state)
        for k in range(5):
            a, b = (
                again.step(load=N[k], omega=W[k], dt=0.04),
                here.step(load=N[k], omega=W[k], dt=0.04),
            )
            np.testing.assert_array_equal(a.total_pressure, b.total_pressure)
        _same(again.state, here.state)
        again.close()
    finally:
        child.close()


def test_a_step_sent_ahead_is_collected_later_and_nothing_else_goes_meanwhile(
    child: SolverProcess,
) -> None:
    here = Solver(P)
    child.submit(**_inputs(0))
    with pytest.raises(HipMehlError, match='in flight'):
        child.submit(**_inputs(1))
    with pytest.raises(HipMehlError, match="'restore' while a step is in flight"):
        child.restore(here.state)
    r = child.collect()
    assert np.array_equal(r.pressure, here.step(**_inputs(0)).pressure)
    _same(child.state, here.state)
    with pytest.raises(HipMehlError, match='no step in flight'):
        child.collect()


def test_a_parameter_change_reaches_the_child(child: SolverProcess) -> None:
    here = Solver(P)
    for s in (child, here):
        s.step(**_inputs(0))
        s.parameters = Parameters(**{**P.to_dict(), 'clearance': 80e-6})
    assert child.step(**_inputs(1)).p_max == here.step(**_inputs(1)).p_max
    assert child.parameters.clearance == 80e-6


def test_a_solver_error_arrives_as_raised_and_leaves_the_state(child: SolverProcess) -> None:
    child.step(**_inputs(0))
    before = child.state
    with pytest.raises(ParameterError, match=r'dt = -1\.0: must be a positive'):
        child.step(load=LOAD, omega=OMEGA, dt=-1.0)
    _same(child.state, before)
    with pytest.raises(ParameterError, match=r'state\.pressure has shape'):
        child.restore(Solver(Parameters(n_theta=11, n_phi=11)).state)
    child.step(**_inputs(1))  # and it goes on


def test_a_killed_child_costs_the_sample_and_a_new_one_goes_on(child: SolverProcess) -> None:
    child.step(**_inputs(0))
    before = child.state
    first = child.pid
    assert first is not None
    os.kill(first, signal.SIGKILL)
    with pytest.raises(HipMehlError, match=r'ended \(exit code -9\) during .step.*state before'):
        child.step(**_inputs(1))
    assert child.restarts == 1 and child.pid != first
    _same(child.state, before)
    # the new child continues from that state exactly as a solver restored to it here
    here = Solver(P)
    here.restore(before)
    r, r_here = child.step(**_inputs(1)), here.step(**_inputs(1))
    np.testing.assert_array_equal(r.wear_depth, r_here.wear_depth)


def test_the_child_ends_when_its_parent_is_killed() -> None:
    code = (
        'import os, sys\n'
        'from hip_mehl_ros.node.solver_process import SolverProcess\n'
        'from solver import Parameters\n'
        's = SolverProcess(Parameters(n_theta=9, n_phi=9))\n'
        'print(s.pid, flush=True)\n'
        'sys.stdin.read()\n'
    )
    parent = subprocess.Popen(
        [sys.executable, '-c', code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    assert parent.stdout is not None
    pid = int(parent.stdout.readline())
    assert _alive(pid)
    parent.kill()
    parent.wait(30)
    end = time.monotonic() + 30
    while _alive(pid):
        assert time.monotonic() < end, 'the solver process outlived its parent by 30 s'
        time.sleep(0.05)


def _alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie, ended but not yet reaped, does not)."""
    try:
        with open(f'/proc/{pid}/stat') as f:
            return f.read().rsplit(')', 1)[1].split()[0] != 'Z'
    except FileNotFoundError:
        return False


def test_a_node_with_a_solver_process_answers_as_one_without_and_survives_its_death(
    context, spinner
) -> None:
    from rclpy.parameter import Parameter

    from hip_mehl_ros.node.mehl_node import MehlNode
    from tests.ros.node.test_node import GRID, Probe

    probe = Probe(context)
    spinner.add(probe.node)
    stamps = [1_000_000_000 + k * 15_700_000 for k in range(5)]
    volumes: dict[bool, list[float]] = {}
    for in_child in (False, True):
        node = MehlNode(
            context=context,
            parameter_overrides=[*GRID, Parameter('solver_process', value=in_child)],
        )
        assert isinstance(node.solver, SolverProcess) is in_child
        spinner.add(node)
        spinner.until(probe.connected)
        for got in probe.got.values():
            got.clear()
        for ns in stamps:
            probe.send(ns, LOAD, OMEGA)
        spinner.until(
            lambda: len(probe.got['/mehl/wear']) == len(probe.got['/mehl/state']) == len(stamps)
        )
        volumes[in_child] = [m.volume for m in probe.got['/mehl/wear']]
        if not in_child:
            spinner.executor.remove_node(node)
            spinner.nodes.remove(node)
            node.destroy_node()
    assert volumes[True] == volumes[False]

    # the child killed: that sample is answered with the reason, the next one is solved
    # from the state before it
    assert isinstance(node.solver, SolverProcess)
    before = node.solver.state.wear_depth
    os.kill(node.solver.pid, signal.SIGKILL)  # type: ignore[arg-type]
    probe.got['/mehl/state'].clear()
    for k in (1, 2):
        probe.send(1_000_000_000 + (4 + k) * 15_700_000, LOAD, OMEGA)
        spinner.until(lambda n=k: len(probe.got['/mehl/state']) == n, timeout=60.0)
    lost, solved = probe.got['/mehl/state']
    assert not lost.converged and 'solver process ended (exit code -9)' in lost.error
    assert solved.converged and node.steps == 6 and node.failures == 1
    assert np.all(node.solver.state.wear_depth >= before)
    node.close()
    assert not node.solver._proc.is_alive()
