"""The node over real topics: answers, stamps, pairing, bad samples, parameters."""

from __future__ import annotations

import itertools
import json
import threading
import time
from typing import Any

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistStamped, Vector3Stamped, WrenchStamped
from hip_mehl_msgs.msg import PressureGrid, State, Wear
from rclpy.parameter import Parameter
from std_msgs.msg import String

from hip_mehl_ros import convert
from hip_mehl_ros.node.mehl_node import MehlNode
from hip_mehl_ros.node.parameters import DEFAULT_SETTING
from hip_mehl_ros.topics import latched, reliable
from solver import Parameters, hip_to_cup

GRID = [Parameter('n_theta', value=11), Parameter('n_phi', value=11)]


class Probe:
    """Publishes inputs and collects every output of the node."""

    def __init__(self, context: Any) -> None:
        import rclpy

        self.node = rclpy.create_node('probe', context=context)
        self.wrench = self.node.create_publisher(WrenchStamped, '/hip/wrench', reliable(100))
        self.twist = self.node.create_publisher(TwistStamped, '/hip/twist', reliable(100))
        self.got: dict[str, list[Any]] = {}
        for topic, kind in (
            ('/mehl/state', State),
            ('/mehl/pressure', PressureGrid),
            ('/mehl/wear', Wear),
            ('/mehl/eccentricity', Vector3Stamped),
            ('/diagnostics', DiagnosticArray),
        ):
            self.got[topic] = []
            self.node.create_subscription(kind, topic, self.got[topic].append, reliable(100))
        self.got['/mehl/config'] = []
        self.node.create_subscription(
            String, '/mehl/config', self.got['/mehl/config'].append, latched()
        )

    def send(self, ns: int, force: Any, omega: Any, twist_ns: int | None = None) -> None:
        w, _ = convert.input_messages(
            convert.Sample(ns, np.asarray(force, float), np.asarray(omega, float))
        )
        _, t = convert.input_messages(
            convert.Sample(
                ns if twist_ns is None else twist_ns, np.zeros(3), np.asarray(omega, float)
            )
        )
        self.wrench.publish(w)
        self.twist.publish(t)

    def connected(self) -> bool:
        return (
            self.wrench.get_subscription_count() > 0
            and self.twist.get_subscription_count() > 0
            and all(self.node.count_publishers(t) > 0 for t in self.got)
        )


@pytest.fixture
def setup(context, spinner):
    node = MehlNode(context=context, parameter_overrides=list(GRID))
    probe = Probe(context)
    spinner.add(node, probe.node)
    spinner.until(probe.connected)
    return node, probe, spinner


LOAD = [100.0, 1500.0, -400.0]
OMEGA = [0.2, -0.3, 1.5]


def test_every_output_answers_with_the_input_stamp(setup) -> None:
    node, probe, spin = setup
    stamps = [1_000_000_000 + k * 15_700_000 for k in range(4)]
    for ns in stamps:
        probe.send(ns, LOAD, OMEGA)
    # the latched config arrives on its own schedule: wait for it too
    spin.until(
        lambda: (
            all(len(probe.got[t]) == 4 for t in probe.got if t != '/mehl/config')
            and len(probe.got['/mehl/config']) > 0
        )
    )
    for topic in (
        '/mehl/state',
        '/mehl/pressure',
        '/mehl/wear',
        '/mehl/eccentricity',
        '/diagnostics',
    ):
        assert [convert.stamp_ns(m.header.stamp) for m in probe.got[topic]] == stamps, topic
    states = probe.got['/mehl/state']
    assert all(s.converged for s in states)
    # dt from the stamps, never from wall time; the first sample uses first_dt
    assert [s.dt for s in states[1:]] == pytest.approx([0.0157] * 3)
    assert states[0].dt == pytest.approx(node.get_parameter('first_dt').value)
    # the load is rotated into the cup frame and balanced
    P = node.solver.parameters
    N = hip_to_cup(LOAD, P.inclination, P.anteversion)
    s = states[-1]
    assert [s.load_reference.x, s.load_reference.y, s.load_reference.z] == pytest.approx(N)
    assert np.linalg.norm(
        [s.load.x - N[0], s.load.y - N[1], s.load.z - N[2]]
    ) < P.tol_N * np.linalg.norm(N)
    wear = [w.volume for w in probe.got['/mehl/wear']]
    assert all(b >= a for a, b in itertools.pairwise(wear)) and wear[-1] > 0
    grid = probe.got['/mehl/pressure'][-1]
    assert (grid.n_theta, grid.n_phi) == (11, 11) and len(grid.pressure) == 121
    assert probe.got['/diagnostics'][-1].status[0].level == b'\x00'
    config = json.loads(probe.got['/mehl/config'][-1].data)
    assert config['solver']['n_theta'] == 11 and config['node']['wrench_topic'] == '/hip/wrench'


def test_nearest_stamp_pairing_within_the_tolerance(setup) -> None:
    node, probe, spin = setup
    probe.send(2_000_000_000, LOAD, OMEGA, twist_ns=2_000_300_000)  # 0.3 ms apart
    spin.until(lambda: node.count_subscribers('/hip/wrench') > 0)
    for _ in range(20):
        spin.executor.spin_once(timeout_sec=0.02)
    assert probe.got['/mehl/state'] == []  # exact pairing: no answer yet
    assert node.set_parameters([Parameter('sync_tolerance', value=0.001)])[0].successful
    probe.send(2_015_700_000, LOAD, OMEGA, twist_ns=2_015_900_000)
    spin.until(lambda: len(probe.got['/mehl/state']) == 2)
    assert [convert.stamp_ns(m.header.stamp) for m in probe.got['/mehl/state']] == [
        2_000_000_000,
        2_015_700_000,
    ]


def test_a_bad_sample_is_answered_and_loses_nothing(setup) -> None:
    node, probe, spin = setup
    probe.send(1_000_000_000, LOAD, OMEGA)
    spin.until(lambda: len(probe.got['/mehl/state']) == 1)
    before = node.solver.state.to_arrays()
    probe.send(1_015_700_000, [0.0, float('nan'), 0.0], OMEGA)  # broken telemetry
    probe.send(1_000_000_000 - 5_000_000, LOAD, OMEGA)  # stamp going backwards
    # an answer's state and diagnostics are two messages: wait for both
    spin.until(lambda: len(probe.got['/mehl/state']) == 3 and len(probe.got['/diagnostics']) == 3)
    bad = probe.got['/mehl/state'][1:]
    assert not bad[0].converged and 'wrench.force' in bad[0].error and 'not finite' in bad[0].error
    assert not bad[1].converged and 'does not follow the previous sample' in bad[1].error
    assert probe.got['/diagnostics'][-1].status[0].level == b'\x02'
    after = node.solver.state.to_arrays()
    assert all(np.array_equal(before[k], after[k]) for k in before)
    probe.send(1_031_400_000, LOAD, OMEGA)
    spin.until(lambda: len(probe.got['/mehl/state']) == 4 and len(probe.got['/mehl/pressure']) == 2)
    good = probe.got['/mehl/state'][-1]
    assert good.converged and good.dt == pytest.approx(0.0314)  # from the last good sample
    assert len(probe.got['/mehl/pressure']) == 2


def test_a_wrong_frame_and_an_overload_are_answered_and_change_nothing(setup) -> None:
    node, probe, spin = setup
    probe.send(1_000_000_000, LOAD, OMEGA)
    spin.until(lambda: len(probe.got['/mehl/state']) == 1)
    before = node.solver.state.to_arrays()
    w, t = convert.input_messages(
        convert.Sample(1_015_700_000, np.asarray(LOAD, float), np.asarray(OMEGA, float))
    )
    w.header.frame_id = 'world'
    probe.wrench.publish(w)
    probe.twist.publish(t)
    probe.send(1_031_400_000, [0.0, 25_000.0, 0.0], OMEGA)  # beyond max_load (20 kN)
    spin.until(lambda: len(probe.got['/mehl/state']) == 3 and len(probe.got['/diagnostics']) == 3)
    frame, overload = probe.got['/mehl/state'][1:]
    assert not frame.converged and "frame_id 'world'" in frame.error
    assert "input frame 'hip'" in frame.error
    assert not overload.converged and 'above max_load = 20000 N' in overload.error
    after = node.solver.state.to_arrays()
    assert all(np.array_equal(before[k], after[k]) for k in before)
    probe.send(1_047_100_000, [0.0, 150.0, 0.0], OMEGA)  # the next sample steps on
    spin.until(lambda: len(probe.got['/mehl/state']) == 4)
    assert probe.got['/mehl/state'][-1].converged


def test_an_unpaired_sample_is_answered_with_the_reason(setup) -> None:
    node, probe, spin = setup
    # a wrench whose twist comes 3 ms off (sync_tolerance 0): no partner
    probe.send(1_000_000_000, LOAD, OMEGA, twist_ns=1_003_000_000)
    probe.send(1_015_700_000, LOAD, OMEGA)  # a pair forms after them
    spin.until(lambda: len(probe.got['/mehl/state']) == 3 and len(probe.got['/diagnostics']) == 3)
    states = probe.got['/mehl/state']
    unpaired = sorted(m.error for m in states if not m.converged)
    assert len(unpaired) == 2
    assert unpaired[0].startswith('unpaired twist: no wrench within sync_tolerance = 0 s')
    assert unpaired[1].startswith('unpaired wrench: no twist within sync_tolerance = 0 s')
    assert sum(m.converged for m in states) == 1 and node.steps == 1
    stamps = sorted(convert.stamp_ns(m.header.stamp) for m in states if not m.converged)
    assert stamps == [1_000_000_000, 1_003_000_000]


def _stream(probe: Probe, stamps: list[int], period: float) -> threading.Thread:
    """Publish a sample per ``period`` (s) from a thread of its own, as an implant stream
    does, whatever the node's executor is doing."""

    def run() -> None:
        for ns in stamps:
            probe.send(ns, LOAD, OMEGA)
            time.sleep(period)

    t = threading.Thread(target=run)
    t.start()
    return t


SLOW = [Parameter('n_theta', value=41), Parameter('n_phi', value=41)]
"""Steps of 10-100 ms: slower than the 250 Hz streams below."""


def _slow_node_fed_at_250_hz(
    context: Any, spinner: Any, overrides: list[Parameter], count: int
) -> tuple[MehlNode, Probe, list[Any]]:
    """A 41 x 41 node fed ``count`` samples at 250 Hz; returns it with every answer."""
    node = MehlNode(context=context, parameter_overrides=[*SLOW, *overrides])
    probe = Probe(context)
    spinner.add(node, probe.node)
    spinner.until(probe.connected)
    stamps = [1_000_000_000 + k * 15_700_000 for k in range(count)]
    sender = _stream(probe, stamps, 0.004)
    spinner.until(lambda: len(probe.got['/mehl/state']) == count, timeout=120)
    sender.join()
    return node, probe, probe.got['/mehl/state']


def test_a_solver_slower_than_the_stream_loses_no_sample(context, spinner) -> None:
    # subscription queues of 8 samples; while a step runs, the stream sends several
    qos = [Parameter('qos_depth', value=8)]
    node, probe, states = _slow_node_fed_at_250_hz(context, spinner, qos, 40)
    stamps = [convert.stamp_ns(m.header.stamp) for m in states]
    assert stamps == [1_000_000_000 + k * 15_700_000 for k in range(40)]
    assert all(s.converged for s in states)
    assert [s.dt for s in states[1:]] == pytest.approx([0.0157] * 39)
    # the samples waited in the node, more of them than a subscription queue holds
    assert node.max_backlog_seen > 8
    values = [{v.key: v.value for v in d.status[0].values} for d in probe.got['/diagnostics']]
    assert max(int(v['backlog']) for v in values) > 8
    assert max(float(v['lag_s']) for v in values) > 0.0


def test_past_max_backlog_a_sample_is_answered_with_an_error(context, spinner) -> None:
    limit = [Parameter('max_backlog', value=2)]
    node, _, states = _slow_node_fed_at_250_hz(context, spinner, limit, 20)
    answered = sorted(convert.stamp_ns(m.header.stamp) for m in states)
    assert answered == [1_000_000_000 + k * 15_700_000 for k in range(20)]  # each once
    rejected = [s for s in states if 'max_backlog' in s.error]
    assert rejected and all(not s.converged and 'is not solved' in s.error for s in rejected)
    assert all(s.converged for s in states if s not in rejected)
    assert node.failures == len(rejected) and node.steps == 20 - len(rejected)


def test_an_unexpected_error_is_answered_and_the_node_goes_on(setup, monkeypatch) -> None:
    node, probe, spin = setup
    step = node.solver.step

    def broken(**kwargs: Any) -> Any:
        monkeypatch.setattr(node.solver, 'step', step)  # fails once
        raise RuntimeError('a bug in a step')

    monkeypatch.setattr(node.solver, 'step', broken)
    probe.send(1_000_000_000, LOAD, OMEGA)
    probe.send(1_015_700_000, LOAD, OMEGA)
    spin.until(lambda: len(probe.got['/mehl/state']) == 2)
    first, second = probe.got['/mehl/state']
    assert not first.converged and first.error == 'internal error: RuntimeError: a bug in a step'
    assert second.converged and node.steps == 1 and node.failures == 1


def test_close_stops_after_the_step_in_progress(context, spinner) -> None:
    node = MehlNode(context=context, parameter_overrides=list(SLOW))
    probe = Probe(context)
    spinner.add(node, probe.node)
    spinner.until(probe.connected)
    sender = _stream(probe, [1_000_000_000 + k * 15_700_000 for k in range(30)], 0.001)
    spinner.until(lambda: node.backlog > 0)
    node.close()
    sender.join()
    assert not node._worker.is_alive() and node.backlog == 0
    steps = node.steps
    assert 0 <= steps < 30
    for _ in range(20):  # samples arriving after close are not solved
        spinner.executor.spin_once(timeout_sec=0.01)
    assert node.steps == steps


def test_a_dropout_restarts_the_time_step_instead_of_taking_the_gap(setup) -> None:
    node, probe, spin = setup
    gaps: list[bool] = []
    step = node.solver.step

    def spy(**kw: Any) -> Any:
        gaps.append(kw['after_gap'])
        return step(**kw)

    node.solver.step = spy  # type: ignore[method-assign]
    t0 = 1_000_000_000
    # a 0.2 s gap is a (long) time step; a 15 s one is a telemetry dropout (max_dt 0.25 s)
    for ns in (t0, t0 + 200_000_000, t0 + 15_200_000_000, t0 + 15_215_700_000):
        probe.send(ns, LOAD, OMEGA)
    spin.until(lambda: len(probe.got['/diagnostics']) == 4 and len(probe.got['/mehl/state']) == 4)
    states = probe.got['/mehl/state']
    assert all(s.converged for s in states)
    first_dt = node.get_parameter('first_dt').value
    assert [s.dt for s in states] == pytest.approx([first_dt, 0.2, first_dt, 0.0157])
    status = [d.status[0] for d in probe.got['/diagnostics']]
    assert [st.level for st in status] == [b'\x00', b'\x00', b'\x01', b'\x00']
    assert 'dropout' in status[2].message and 'max_dt' in status[2].message
    # the solver is told, so that substeps do not interpolate across the gap
    assert gaps == [False, False, True, False]


def test_the_walking_projection_leaves_out_the_rests_of_the_stream(context, spinner) -> None:
    rest = [Parameter('rest_duration', value=0.05)]
    node = MehlNode(context=context, parameter_overrides=[*GRID, *rest])
    probe = Probe(context)
    spinner.add(node, probe.node)
    spinner.until(probe.connected)
    # walk 4 samples, stand still 6 (94 ms, longer than rest_duration), walk 2
    omegas = [OMEGA] * 4 + [[0.0, 0.0, 0.0]] * 6 + [OMEGA] * 2
    for k, w in enumerate(omegas):
        probe.send(1_000_000_000 + k * 15_700_000, LOAD, w)
    spinner.until(lambda: len(probe.got['/mehl/wear']) == len(omegas))
    wear = probe.got['/mehl/wear']
    assert [m.rests for m in wear] == [0] * 7 + [1] * 5  # the 4th still sample makes it a rest
    walked = 6 * 0.0157  # the first sample's dt is first_dt = 1.1 / 70 s
    period = node.get_parameter('cycle_period').value
    assert wear[-1].walking_rate == pytest.approx(
        wear[-1].volume / walked * period * 1e6 * 1e9, rel=2e-3
    )
    # eq. (44) on the last cycle counts the rest's time as walking: it projects less
    assert wear[-1].annual_rate < wear[-1].walking_rate


def _answers(context: Any, spinner: Any, node: MehlNode, stamps: list[int]) -> list[Any]:
    probe = Probe(context)
    spinner.add(node, probe.node)
    spinner.until(probe.connected)
    for ns in stamps:
        probe.send(ns, LOAD, OMEGA)
    spinner.until(lambda: len(probe.got['/mehl/state']) == len(stamps))
    spinner.executor.remove_node(probe.node)
    probe.node.destroy_node()
    return probe.got['/mehl/state']


def test_a_restarted_node_resumes_from_its_checkpoint(context, spinner, tmp_path) -> None:
    stamps = [1_000_000_000 + k * 15_700_000 for k in range(5)]
    straight = MehlNode(context=context, parameter_overrides=list(GRID), name='straight')
    reference = _answers(context, spinner, straight, stamps)
    spinner.executor.remove_node(straight)
    straight.destroy_node()
    spinner.nodes.remove(straight)
    cp = [Parameter('checkpoint', value=str(tmp_path / 'live.npz'))]
    first = MehlNode(context=context, parameter_overrides=[*GRID, *cp])
    _answers(context, spinner, first, stamps[:3])
    state = first.solver.state.to_arrays()
    spinner.executor.remove_node(first)
    first.destroy_node()  # the checkpoint is written when the node stops
    spinner.nodes.remove(first)
    second = MehlNode(context=context, parameter_overrides=[*GRID, *cp])
    resumed = second.solver.state.to_arrays()
    assert all(np.array_equal(state[k], resumed[k]) for k in state)
    assert second.steps == 3
    rest = _answers(context, spinner, second, stamps[3:])
    # the same answers, to the bit, as the node that never stopped
    assert [s.dt for s in rest] == [s.dt for s in reference[3:]]
    for a, b in zip(rest, reference[3:], strict=True):
        assert (a.eccentricity.x, a.eccentricity.y, a.eccentricity.z, a.p_max) == (
            b.eccentricity.x,
            b.eccentricity.y,
            b.eccentricity.z,
            b.p_max,
        )


def test_the_checkpoint_is_written_every_checkpoint_every_steps(context, spinner, tmp_path) -> None:
    from hip_mehl_ros.node import checkpoint

    path = tmp_path / 'live.npz'
    cp = [Parameter('checkpoint', value=str(path)), Parameter('checkpoint_every', value=2)]
    node = MehlNode(context=context, parameter_overrides=[*GRID, *cp])
    stamps = [1_000_000_000 + k * 15_700_000 for k in range(3)]
    _answers(context, spinner, node, stamps)
    # written after step 2, not yet after step 3: what a crash now would leave
    saved = checkpoint.load(path)
    assert saved.steps == 2 and saved.last_ns == stamps[1]
    node.close()
    assert checkpoint.load(path).steps == 3


def test_older_checkpoints_are_kept_beside_the_last(context, spinner, tmp_path) -> None:
    from hip_mehl_ros.node import checkpoint

    path = tmp_path / 'live.npz'
    cp = [
        Parameter('checkpoint', value=str(path)),
        Parameter('checkpoint_every', value=1),
        Parameter('checkpoint_keep', value=2),
    ]
    node = MehlNode(context=context, parameter_overrides=[*GRID, *cp])
    stamps = [1_000_000_000 + k * 15_700_000 for k in range(4)]
    _answers(context, spinner, node, stamps)
    try:  # the checkpoint is written after the answer is published
        spinner.until(lambda: path.exists() and checkpoint.load(path).steps == 4)
        assert checkpoint.load(tmp_path / 'live.npz.1').steps == 3
        assert checkpoint.load(tmp_path / 'live.npz.2').steps == 2
        assert not (tmp_path / 'live.npz.3').exists()
    finally:
        node.destroy_node()


def test_a_checkpoint_of_other_parameters_is_refused(context, tmp_path) -> None:
    from hip_mehl_ros.errors import HipMehlError

    cp = [Parameter('checkpoint', value=str(tmp_path / 'live.npz'))]
    node = MehlNode(context=context, parameter_overrides=[*GRID, *cp])
    node.destroy_node()  # writes the checkpoint
    other = [Parameter('n_theta', value=13), Parameter('n_phi', value=11), *cp]
    with pytest.raises(HipMehlError, match=r'written with other solver parameters: n_theta = 11'):
        MehlNode(context=context, parameter_overrides=other)


def test_parameters_are_validated_with_a_reason(context) -> None:
    node = MehlNode(context=context, parameter_overrides=list(GRID))
    try:
        r = node.set_parameters([Parameter('n_theta', value=21)])[0]
        assert not r.successful and 'read-only' in r.reason
        r = node.set_parameters([Parameter('clearance', value=-1e-6)])[0]
        assert not r.successful and 'Parameters.clearance = -1e-06: must be positive' in r.reason
        r = node.set_parameters([Parameter('algorithm', value='fastest')])[0]
        assert not r.successful and "algorithm = 'fastest'" in r.reason
        r = node.set_parameters([Parameter('sync_tolerance', value=-0.5)])[0]
        assert not r.successful and 'sync_tolerance' in r.reason
        r = node.set_parameters([Parameter('max_backlog', value=0)])[0]
        assert not r.successful and 'max_backlog = 0: must be a positive' in r.reason
        r = node.set_parameters([Parameter('checkpoint_every', value=0)])[0]
        assert not r.successful and 'checkpoint_every = 0: must be a positive' in r.reason
        r = node.set_parameters([Parameter('checkpoint_keep', value=-1)])[0]
        assert not r.successful and 'checkpoint_keep = -1: must be a number of older' in r.reason
        r = node.set_parameters([Parameter('checkpoint', value='/tmp/x.npz')])[0]
        assert not r.successful and 'read-only' in r.reason
        r = node.set_parameters([Parameter('max_dt', value=0.0)])[0]
        assert not r.successful and 'max_dt = 0.0: must be a positive number of seconds' in r.reason
        r = node.set_parameters([Parameter('max_load', value=-1.0)])[0]
        assert not r.successful and 'max_load = -1.0: must be a positive force' in r.reason
        r = node.set_parameters([Parameter('grid_grading', value=3.0)])[0]
        assert not r.successful and 'read-only' in r.reason
        # ros2 param describe: every parameter says what it is
        described = {
            d.name: d for d in node.describe_parameters(['clearance', 'cavitation', 'max_dt'])
        }
        assert described['clearance'].description.startswith('Radial clearance c = R - r (m)')
        assert "Default here: 'jfo'" in described['cavitation'].description
        assert described['cavitation'].read_only
        assert 'dropout' in described['max_dt'].description
        assert node.solver.parameters == Parameters(
            **{**DEFAULT_SETTING, 'n_theta': 11, 'n_phi': 11}
        )
        assert node.set_parameters([Parameter('clearance', value=80e-6)])[0].successful
        assert node.solver.parameters.clearance == 80e-6
        assert all(node.has_parameter(f) for f in Parameters().to_dict())
    finally:
        node.destroy_node()


def test_invalid_startup_parameters_fail_clearly(context) -> None:
    from hip_mehl_ros.errors import HipMehlError

    with pytest.raises(HipMehlError, match=r'invalid node parameters: Parameters.n_phi = 3'):
        MehlNode(context=context, parameter_overrides=[Parameter('n_phi', value=3)])
    with pytest.raises(HipMehlError, match=r'invalid node parameters: max_dt = -1.0: must be'):
        MehlNode(context=context, parameter_overrides=[*GRID, Parameter('max_dt', value=-1.0)])


def test_a_held_node_queues_until_released(context, spinner) -> None:
    """``hold``: samples that come before the recorder listens wait, then every one is
    solved in order (``hip-mehl node --record``)."""
    node = MehlNode(context=context, parameter_overrides=list(GRID), hold=True)
    probe = Probe(context)
    spinner.add(node, probe.node)
    spinner.until(probe.connected)
    stamps = [1_000_000_000 + k * 15_700_000 for k in range(3)]
    for ns in stamps:
        probe.send(ns, LOAD, OMEGA)
    spinner.until(lambda: node.backlog == 3)
    for _ in range(10):
        spinner.executor.spin_once(timeout_sec=0.02)
    assert node.steps == 0 and not probe.got['/mehl/state']
    node.release()
    spinner.until(lambda: len(probe.got['/mehl/state']) == 3)
    assert [convert.stamp_ns(s.header.stamp) for s in probe.got['/mehl/state']] == stamps
    assert all(s.converged for s in probe.got['/mehl/state'])


def test_an_unknown_startup_parameter_is_refused_with_the_closest_names(context) -> None:
    from hip_mehl_ros.errors import HipMehlError

    with pytest.raises(
        HipMehlError, match=r'substep: not a node or solver .*did you mean substeps'
    ):
        MehlNode(context=context, parameter_overrides=[*GRID, Parameter('substep', value=4)])


def test_setting_an_undeclared_parameter_over_the_service_is_refused(context, spinner) -> None:
    import rclpy
    from rcl_interfaces.srv import SetParameters

    node = MehlNode(context=context, parameter_overrides=list(GRID))
    client_node = rclpy.create_node('param_client', context=context)
    spinner.add(node, client_node)
    client = client_node.create_client(SetParameters, '/hip_mehl/set_parameters')
    spinner.until(lambda: client.service_is_ready())
    request = SetParameters.Request(parameters=[Parameter('substep', value=4).to_parameter_msg()])
    future = client.call_async(request)
    spinner.until(future.done)
    result = future.result().results[0]
    assert not result.successful
    assert 'substep: not a node or solver parameter; did you mean substeps' in result.reason
    assert node.solver.parameters.substeps == DEFAULT_SETTING['substeps']


def _real_time_factors(probe: Any) -> list[float]:
    out = []
    for m in probe.got['/diagnostics']:
        values = {kv.key: kv.value for kv in m.status[0].values}
        if 'real_time_factor' in values:
            out.append(float(values['real_time_factor']))
    return out


@pytest.mark.parametrize(('spacing_s', 'above'), [(1e-6, True), (0.2, False)])
def test_the_real_time_factor_says_whether_the_node_keeps_up(
    setup, spacing_s: float, above: bool
) -> None:
    # stamps 1 us apart: no step solves that fast; 0.2 s apart: every step does
    _, probe, spinner = setup
    for k in range(6):
        probe.send(10**9 + round(k * spacing_s * 1e9), LOAD, OMEGA)
    spinner.until(lambda: len(_real_time_factors(probe)) >= 6)
    factors = _real_time_factors(probe)
    assert np.isnan(factors[0])  # no period before the second sample
    assert all((f > 1.0) == above for f in factors[1:])
