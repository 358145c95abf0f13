"""The MEHL node: one solver step per paired wrench/twist sample.

Subscribes ``/hip/wrench`` and ``/hip/twist`` (hip frame), pairs them by header stamp (exact,
or nearest within ``sync_tolerance``), takes dt from the stamps, and publishes for every
sample, stamped with the sample's stamp: ``/mehl/state`` (also when the step fails, with
``converged = false`` and the reason) and ``/diagnostics``; for converged steps also
``/mehl/eccentricity``, ``/mehl/pressure`` and ``/mehl/wear``. ``/mehl/config`` (latched)
carries the solver parameters as JSON.

The subscription callbacks only pair the samples and queue them; a worker thread solves
them in stamp order. So the executor keeps taking messages off the middleware while a step
runs: a solver slower than the input stream builds a backlog in the node (reported on
``/diagnostics`` as ``backlog`` and ``lag_s``, and logged), instead of overflowing the
subscriptions' keep-last queues, where samples would be lost without a word, and a recorder
in the same executor keeps recording every input. Past ``max_backlog`` queued samples a new
sample is answered at once with an error (it is still in a recording's inputs).
"""

from __future__ import annotations

import difflib
import json
import math
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable
from dataclasses import fields
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from hip_mehl_ros import checkpoint, convert
from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.live_view import VIEW_FIELDS
from hip_mehl_ros.projection import WalkingProjection, WearProjection
from hip_mehl_ros.recorder import RECORDER_NAME
from hip_mehl_ros.solver_process import SolverProcess
from solver import ParameterError, Parameters, Solver, SolverError, hip_to_cup

READ_ONLY = (
    'n_theta',
    'n_phi',
    'grid_grading',
    'band_theta_lo',
    'band_theta_hi',
    'band_phi_lo',
    'band_phi_hi',
    'start',
    'qos_depth',
    'wrench_topic',
    'twist_topic',
    'checkpoint',
    'foxglove_port',
    'pressure_image',
    'solver_process',
)
"""Parameters fixed for the node's life (the grid, the subscriptions, the views)."""
SOLVER_FIELDS = tuple(f.name for f in fields(Parameters))
NODE_DEFAULTS: dict[str, Any] = {
    'wrench_topic': '/hip/wrench',
    'twist_topic': '/hip/twist',
    'qos_depth': 1000,
    'sync_tolerance': 0.0,
    'first_dt': 1.1 / 70,
    'cycle_period': 1.1,
    'max_backlog': 100_000,
    'max_dt': 0.25,
    'checkpoint': '',
    'checkpoint_every': 70,
    'input_frame': 'hip',
    'max_load': 20000.0,
    'rest_omega': 0.05,
    'rest_duration': 2.0,
    'foxglove_port': -1,
    'pressure_image': False,
    'view_field': 'pressure',
    'solver_process': False,
}
"""The node's own parameters: topics, QoS depth, pairing tolerance (s), dt of the first
sample (s), the gait period used for the annual wear projection (s), the most paired
samples that may wait for the solver, the longest gap between samples (s) still taken
as one time step (a longer one is a dropout: the step after it uses ``first_dt``), the
checkpoint file (empty: none) with the number of steps between its writes, the frame_id the
inputs must carry, and the largest load magnitude taken (N; about 8 times a heavy person's
weight, above the hip's in-vivo peaks of 2.5-9 times body weight): a sample beyond it is
answered with an error and leaves the state alone; and what is a rest for the walking
projection on ``/mehl/wear`` (:class:`~hip_mehl_ros.projection.WalkingProjection`): |omega|
below ``rest_omega`` rad/s for at least ``rest_duration`` s; the live view: a Foxglove
WebSocket on 127.0.0.1 at ``foxglove_port`` (-1: none, 0: any free port;
:mod:`hip_mehl_ros.live_view`) and ``pressure_image``, the ``sensor_msgs/Image`` preview on
``/mehl/pressure_image``; neither costs anything unless asked for; and ``solver_process``:
the solver in a child process of its own (:mod:`hip_mehl_ros.solver_process`; ``hip-mehl
node`` turns it on) instead of a thread of the node's, so that the callbacks never wait
for the solver's hold of the interpreter lock."""


def _seconds(value: Any) -> bool:
    return isinstance(value, float) and math.isfinite(value) and value >= 0


def _count(value: Any) -> bool:
    return isinstance(value, int) and value >= 1


NODE_CHECKS: dict[str, tuple[Callable[[Any], bool], str]] = {
    'sync_tolerance': (_seconds, 'a non-negative number of seconds'),
    'first_dt': (lambda v: _seconds(v) and v > 0, 'a positive number of seconds'),
    'max_dt': (lambda v: _seconds(v) and v > 0, 'a positive number of seconds'),
    'cycle_period': (lambda v: _seconds(v) and v > 0, 'a positive number of seconds'),
    'max_backlog': (_count, 'a positive number of samples'),
    'checkpoint_every': (_count, 'a positive number of samples'),
    'max_load': (lambda v: _seconds(v) and v > 0, 'a positive force in newtons'),
    'rest_omega': (lambda v: _seconds(v) and v > 0, 'a positive angular speed in rad/s'),
    'rest_duration': (lambda v: _seconds(v) and v > 0, 'a positive number of seconds'),
    'view_field': (
        lambda v: v in VIEW_FIELDS,
        "pressure, film or wear (what colours the live view's cup)",
    ),
    'foxglove_port': (
        lambda v: isinstance(v, int) and -1 <= v <= 65535,
        '-1 (off), 0 (any free port) or a port number',
    ),
    'input_frame': (lambda v: isinstance(v, str) and bool(v), 'a non-empty frame_id'),
}
"""What each checked node parameter must be: (test, description for the reason)."""
INPUT_DEPTH = 10_000
"""Keep-last depth of the input subscriptions (and of a recorder's): the samples the
middleware holds for each input topic while the callbacks wait, 10 s at 1 kHz (a few MB;
``qos_depth`` sets the outputs')."""
BEHIND_WARNING_S = 1.0
"""Lag (s) between a sample's arrival and its step above which the node warns (at most
every :data:`WARNING_INTERVAL_S`)."""
WARNING_INTERVAL_S = 10.0
DEFAULT_SETTING: dict[str, Any] = {'n_theta': 41, 'n_phi': 41, 'grid_grading': 2.0, 'substeps': 2}
"""The node's and replay's default grid and time step (docs/accuracy.md, "Work
against precision"): the setting that meets the accuracy floors of the converged
reference at the least cost. The solver's own defaults (``solver.Parameters()``) stay the
paper's Table 1 (100 x 100 nodes, one step per sample)."""
DECLARED: dict[str, Any] = {**Parameters().to_dict(), **DEFAULT_SETTING, **NODE_DEFAULTS}
"""Every parameter the node declares, with its default (which fixes its type)."""


def unknown_parameter(
    name: str, known: list[str] | None = None, what: str = 'node or solver'
) -> str:
    """The reason a parameter ``name`` is refused: not one the node declares (or of
    ``known``, a ``what`` parameter), with the closest names."""
    names = sorted(DECLARED) if known is None else known
    close = difflib.get_close_matches(name, names, n=3, cutoff=0.6)
    hint = f'; did you mean {" or ".join(close)}?' if close else ''
    return f'{name}: not a {what} parameter{hint}'


def as_declared(name: str, value: Any) -> Any:
    """``value`` in the type the node declares for ``name``: an integer given for a
    floating-point parameter (``clearance=1``) becomes a float; others pass unchanged."""
    if isinstance(DECLARED.get(name), float) and type(value) is int:
        return float(value)
    return value


IMAGE_TOPIC = '/mehl/pressure_image'
IMAGE_TYPE = 'sensor_msgs/msg/Image'
CONFIG_TOPIC = '/mehl/config'
STATE_TOPIC = '/mehl/state'
OUTPUT_TOPICS = {
    '/mehl/eccentricity': 'geometry_msgs/msg/Vector3Stamped',
    '/mehl/pressure': 'hip_mehl_msgs/msg/PressureGrid',
    '/mehl/wear': 'hip_mehl_msgs/msg/Wear',
    STATE_TOPIC: 'hip_mehl_msgs/msg/State',
    '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
    CONFIG_TOPIC: 'std_msgs/msg/String',
}


def reliable(depth: int) -> QoSProfile:
    """Reliable, keep-last ``depth`` (deep enough for lossless replay with flow control)."""
    return QoSProfile(
        depth=depth, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST
    )


def latched() -> QoSProfile:
    """Reliable, transient-local depth 1: late subscribers get the last message."""
    return QoSProfile(
        depth=1,
        reliability=ReliabilityPolicy.RELIABLE,
        history=HistoryPolicy.KEEP_LAST,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )


class Pending(NamedTuple):
    """A paired sample waiting for the solver."""

    wrench: Any
    twist: Any
    arrived: float
    """``time.monotonic()`` when it was paired, s."""


class Pace:
    """The node's real-time factor: its recent step time over the stream's recent sample
    period (the spacing of the stamps), each the mean of the last :data:`PACE_SAMPLES`
    solved samples; above 1 the node falls behind a live stream."""

    def __init__(self) -> None:
        self.steps: deque[float] = deque(maxlen=PACE_SAMPLES)
        self.periods: deque[float] = deque(maxlen=PACE_SAMPLES)
        self.above = False
        """Whether the factor has passed 1 and not yet fallen below 0.9 again."""

    def crossed(self, factor: float) -> bool:
        """Whether ``factor`` passes 1 now (once; again only after it has fallen below
        0.9)."""
        if factor > 1.0 and not self.above:
            self.above = True
            return True
        if factor < 0.9:
            self.above = False
        return False

    def update(self, step_s: float, period_s: float) -> float:
        """Add one solved sample (``period_s`` NaN for the first); the factor, NaN before
        a period is known."""
        self.steps.append(step_s)
        if math.isfinite(period_s) and period_s > 0:
            self.periods.append(period_s)
        if not self.periods:
            return math.nan
        return (sum(self.steps) / len(self.steps)) / (sum(self.periods) / len(self.periods))


PACE_SAMPLES = 70
"""Samples the real-time factor averages over (one gait cycle at the paper's rate)."""


class MehlNode(Node):
    """rclpy node around :class:`solver.Solver`; steps run on a worker thread of its own.

    Call :meth:`close` (or :meth:`destroy_node`) to stop the worker; it finishes the step
    in progress, and samples still queued are not solved (they are logged). With the
    ``checkpoint`` parameter the node continues from that file if it exists, and writes it
    every ``checkpoint_every`` steps and when it stops. With ``hold=True`` it takes and
    queues samples but solves none until :meth:`wait_for_subscribers` (or :meth:`release`),
    so that a recorder in another process has every answer. With ``live=False`` (a replay,
    which plays as fast as the node answers or paces itself) the node does not log when its
    real-time factor passes 1; ``/diagnostics`` carries the factor all the same.
    """

    def __init__(
        self,
        *,
        context: Any = None,
        parameter_overrides: list[Any] | None = None,
        name: str = 'hip_mehl',
        hold: bool = False,
        live: bool = True,
    ) -> None:
        super().__init__(name, context=context, parameter_overrides=parameter_overrides or [])
        # overrides (and --ros-args -p) of names the node does not declare would be dropped
        # without a word: a mistyped name would run with the default
        given = getattr(self, '_parameter_overrides', {}) or {}
        unknown = sorted(k for k in given if k not in DECLARED and k != 'use_sim_time')
        if unknown:
            msg = f'invalid node parameters: {unknown_parameter(unknown[0])}'
            Node.destroy_node(self)
            raise HipMehlError(msg)
        for key, value in DECLARED.items():
            self.declare_parameter(key, value, ParameterDescriptor(read_only=key in READ_ONLY))
        own = self._on_set_parameters([self.get_parameter(k) for k in NODE_DEFAULTS])
        if not own.successful:
            msg = f'invalid node parameters: {own.reason}'
            raise HipMehlError(msg)
        try:
            P = self._solver_parameters({})
            self.solver: Solver | SolverProcess = (
                SolverProcess(P) if self.get_parameter('solver_process').value else Solver(P)
            )
        except ParameterError as exc:
            msg = f'invalid node parameters: {exc}'
            raise HipMehlError(msg) from None
        self.add_on_set_parameters_callback(self._on_set_parameters)
        depth = int(self.get_parameter('qos_depth').value)
        self._wrenches: dict[int, Any] = {}
        self._twists: dict[int, Any] = {}
        self._last_ns: int | None = None
        self._wear = WearProjection()
        self._walking = WalkingProjection()
        self.annual_rate = math.nan
        """The last projected annual wear rate published on /mehl/wear, mm^3/year."""
        self.steps = 0
        self.failures = 0
        self.max_backlog_seen = 0
        """The longest queue of samples waiting for the solver so far."""
        self.last_lag = 0.0
        """How long the last solved sample waited for the solver, s."""
        self._pace = Pace()
        self._live = live
        """Whether the node serves a live stream (a replay paces itself and says so)."""
        self._inbox: deque[Pending] = deque()
        self._wake = threading.Condition()
        self._stopping = False
        self._step_lock = threading.Lock()
        """Held by a step; parameter changes wait for it."""
        self._warned_at = -math.inf
        self._released = not hold
        """Whether the worker may solve (at once, unless ``hold``; under ``_wake``)."""
        self._worker = threading.Thread(target=self._work, name='hip_mehl-solver', daemon=True)
        path = str(self.get_parameter('checkpoint').value)
        self._checkpoint = Path(path) if path else None
        self._saved_steps = 0
        self.resumed: checkpoint.Checkpoint | None = None
        """The checkpoint this node started from, if any."""
        if self._checkpoint is not None and self._checkpoint.exists():
            try:
                self._resume(checkpoint.load(self._checkpoint))
            except BaseException:
                if isinstance(self.solver, SolverProcess):
                    self.solver.close()
                raise
        self.create_subscription(
            self._msg('geometry_msgs/msg/WrenchStamped'),
            self.get_parameter('wrench_topic').value,
            self._on_wrench,
            reliable(max(depth, INPUT_DEPTH)),
        )
        self.create_subscription(
            self._msg('geometry_msgs/msg/TwistStamped'),
            self.get_parameter('twist_topic').value,
            self._on_twist,
            reliable(max(depth, INPUT_DEPTH)),
        )
        self._pub = {
            topic: self.create_publisher(
                self._msg(kind), topic, latched() if topic == CONFIG_TOPIC else reliable(depth)
            )
            for topic, kind in OUTPUT_TOPICS.items()
        }
        self._image_pub = None
        if self.get_parameter('pressure_image').value:
            self._image_pub = self.create_publisher(
                self._msg(IMAGE_TYPE), IMAGE_TOPIC, reliable(depth)
            )
        self.live_view = None
        port = int(self.get_parameter('foxglove_port').value)
        if port >= 0:
            from hip_mehl_ros.live_view import LiveView

            P = self.solver.parameters
            self.live_view = LiveView(port, self.solver.grid.r_hat, P.cup_radius, P.clearance)
            self.get_logger().info(f'live view: Foxglove WebSocket at {self.live_view.url}')
        self._publish_config()
        self._worker.start()

    def wait_for_subscribers(
        self, executor: Any, timeout: float, subscriber: str = RECORDER_NAME
    ) -> None:
        """Spin ``executor`` until the node ``subscriber`` (a recorder in another process)
        subscribes every output topic and every subscriber seen is matched, so that no
        answer is published before it listens (another subscriber of a topic, a viewer,
        does not stand in for it); then :meth:`release` the worker. Samples that come in the
        meantime are queued."""
        end = time.monotonic() + timeout
        while missing := self._not_listening(subscriber):
            if time.monotonic() > end:
                msg = f'{subscriber} did not subscribe {", ".join(missing)} within {timeout:g} s'
                raise HipMehlError(msg)
            executor.spin_once(timeout_sec=0.05)
        self.release()

    def release(self) -> None:
        """Let the worker solve the queued samples and the ones to come (see ``hold``)."""
        with self._wake:
            self._released = True
            self._wake.notify()

    def _not_listening(self, subscriber: str) -> list[str]:
        """The output topics that ``subscriber`` does not subscribe yet, or where not every
        subscription seen in the graph is matched to the publisher."""
        missing = []
        for topic, pub in sorted(self._pub.items()):
            seen = self.get_subscriptions_info_by_topic(topic)
            names = {info.node_name for info in seen}
            if subscriber not in names or pub.get_subscription_count() < len(seen):
                missing.append(topic)
        return missing

    # --- worker --------------------------------------------------------------------

    @property
    def backlog(self) -> int:
        """Paired samples waiting for the solver."""
        return len(self._inbox)

    def close(self) -> None:
        """Stop the worker after the step in progress and write the checkpoint, if any;
        samples still queued are logged. Once; later calls do nothing."""
        with self._wake:
            if self._stopping:
                return
            self._stopping = True
            left = len(self._inbox)
            self._inbox.clear()
            self._wake.notify_all()
        if self._worker.is_alive() and self._worker is not threading.current_thread():
            self._worker.join()
        self._save_checkpoint()
        if isinstance(self.solver, SolverProcess):
            self.solver.close()
        if self.live_view is not None:
            self.live_view.stop()
        if left:
            self.get_logger().warning(
                f'stopped with {left} paired sample(s) not solved (a recording has them as '
                'inputs; replaying it solves them)'
            )

    def destroy_node(self) -> None:
        self.close()
        super().destroy_node()

    def _publish_views(
        self, ns: int, result: Any, load: Any, annual: float, walking: float
    ) -> None:
        """The image preview and the live view of a step, if asked for (a failure to send
        is logged; the step stands)."""
        if self._image_pub is None and self.live_view is None:
            return
        from hip_mehl_ros.live_view import pressure_image

        try:
            rgb = pressure_image(result.total_pressure)  # one image for both views
            if self._image_pub is not None:
                self._image_pub.publish(convert.image_message(ns, rgb))
            if self.live_view is not None:
                summary = {
                    'p_max': result.p_max,
                    'h_min': result.h_min,
                    'wear_volume': result.wear_volume,
                    'annual_rate': annual,
                    'walking_rate': walking,
                }
                mesh = None  # the pressure: the image's own colours
                if self.get_parameter('view_field').value != 'pressure':
                    mesh = pressure_image(*self._view_colour(result))
                self.live_view.publish(ns, rgb, result.eccentricity, load, summary, mesh)
        except Exception as exc:
            self.get_logger().error(f'sample at {ns} ns: live view not sent ({exc})')

    def _view_colour(self, result: Any) -> tuple[Any, float]:
        """The field that colours the live view's cup (``view_field``) and its scale."""
        from hip_mehl_ros.live_view import FILM_SCALE_M, PRESSURE_SCALE_PA

        field = str(self.get_parameter('view_field').value)
        if field == 'film':
            return result.film, FILM_SCALE_M
        if field == 'wear':
            return result.wear_depth, max(float(np.max(result.wear_depth)), 1e-30)
        return result.total_pressure, PRESSURE_SCALE_PA

    # --- checkpoint ------------------------------------------------------------------

    def _resume(self, cp: checkpoint.Checkpoint) -> None:
        """Continue from a checkpoint written with the same solver parameters."""
        mine = self.solver.parameters.to_dict()
        # a field that an older version did not have was at today's default then
        theirs = {**Parameters().to_dict(), **cp.config.get('solver', {})}
        differ = [
            f'{k} = {theirs.get(k)!r} (node: {v!r})' for k, v in mine.items() if theirs.get(k) != v
        ]
        if differ:
            msg = (
                f'{self._checkpoint}: written with other solver parameters: '
                + ', '.join(differ)
                + '; start with the same parameters or another checkpoint file'
            )
            raise HipMehlError(msg)
        self.solver.restore(cp.state)
        self._last_ns = cp.last_ns
        self.steps = self._saved_steps = cp.steps
        self._wear = WearProjection(cp.wear_history)
        self._walking = WalkingProjection(cp.activity)
        self.resumed = cp
        self.get_logger().info(
            f'resumed from {self._checkpoint}: {cp.steps} steps, last sample at {cp.last_ns} ns'
        )

    def _save_checkpoint(self) -> None:
        """Write the checkpoint (a failure is logged; the node goes on)."""
        if self._checkpoint is None:
            return
        cp = checkpoint.Checkpoint(
            self.solver.state,
            self._last_ns,
            self.steps,
            self._wear.history,
            self.config(),
            self._walking.activity,
        )
        try:
            checkpoint.save(self._checkpoint, cp)
        except OSError as exc:
            self.get_logger().error(f'{self._checkpoint}: checkpoint not written ({exc})')
            return
        self._saved_steps = self.steps

    def _enqueue(self, wrench: Any, twist: Any) -> None:
        limit = int(self.get_parameter('max_backlog').value)
        with self._wake:
            stopping = self._stopping
            if not stopping and len(self._inbox) < limit:
                self._inbox.append(Pending(wrench, twist, time.monotonic()))
                self.max_backlog_seen = max(self.max_backlog_seen, len(self._inbox))
                self._wake.notify()
                return
        ns = convert.stamp_ns(wrench.header.stamp)
        why = (
            'the node is stopping'
            if stopping
            else f'{limit} samples already wait for the solver (max_backlog)'
        )
        error = (
            f'HipMehlError: {why}; the sample at {ns} ns is not solved (a recording has it '
            'as an input)'
        )
        self._answer_error(ns, error, time.perf_counter())

    def _work(self) -> None:
        while True:
            with self._wake:
                while not (self._inbox and self._released) and not self._stopping:
                    self._wake.wait()
                if self._stopping:
                    return
                item = self._inbox.popleft()
            lag = time.monotonic() - item.arrived
            self.last_lag = lag
            try:
                with self._step_lock:
                    self.process(item.wrench, item.twist, lag=lag)
            except Exception as exc:  # a bug must not stop the node: answer and go on
                ns = convert.stamp_ns(item.wrench.header.stamp)
                self.get_logger().error(traceback.format_exc())
                self._answer_error(ns, f'internal error: {type(exc).__name__}: {exc}', 0.0)

    @staticmethod
    def _msg(kind: str) -> Any:
        return convert.message_class(kind)

    # --- parameters ------------------------------------------------------------------

    def _solver_parameters(self, changes: dict[str, Any]) -> Parameters:
        values = {k: self.get_parameter(k).value for k in SOLVER_FIELDS}
        values.update({k: v for k, v in changes.items() if k in SOLVER_FIELDS})
        return Parameters(**values)

    def set_parameters_atomically(self, parameter_list: list[Any]) -> SetParametersResult:
        """As rclpy's, but a name the node does not declare (``ros2 param set`` with a
        typo) is refused with a reason that names it and the closest declared names."""
        for p in parameter_list:
            if not self.has_parameter(p.name):
                return SetParametersResult(successful=False, reason=unknown_parameter(p.name))
        return super().set_parameters_atomically(parameter_list)

    def _on_set_parameters(self, params: list[Any]) -> SetParametersResult:
        changes = {p.name: p.value for p in params}
        for name, value in changes.items():
            rule = NODE_CHECKS.get(name)
            if rule is not None and not rule[0](value):
                return SetParametersResult(
                    successful=False, reason=f'{name} = {value!r}: must be {rule[1]}'
                )
        if any(k in SOLVER_FIELDS for k in changes):
            try:
                new = self._solver_parameters(changes)
            except (ParameterError, TypeError) as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            with self._step_lock:
                self.solver.parameters = new
            self._publish_config(new)
        return SetParametersResult(successful=True)

    def config(self, P: Parameters | None = None) -> dict[str, Any]:
        """Solver and node parameters (what reproduces a run)."""
        P = P or self.solver.parameters
        node = {k: self.get_parameter(k).value for k in NODE_DEFAULTS}
        frames = {'input': str(self.get_parameter('input_frame').value), 'output': 'cup'}
        return {'solver': P.to_dict(), 'node': node, 'frames': frames}

    def _publish_config(self, P: Parameters | None = None) -> None:
        m = self._msg('std_msgs/msg/String')()
        m.data = json.dumps(self.config(P), sort_keys=True)
        self._pub[CONFIG_TOPIC].publish(m)

    # --- input -----------------------------------------------------------------------

    def _on_wrench(self, m: Any) -> None:
        self._wrenches[convert.stamp_ns(m.header.stamp)] = m
        self._pair()

    def _on_twist(self, m: Any) -> None:
        self._twists[convert.stamp_ns(m.header.stamp)] = m
        self._pair()

    def _pair(self) -> None:
        tol = round(float(self.get_parameter('sync_tolerance').value) * 1e9)
        while self._wrenches and self._twists:
            pair = None
            for ns in sorted(self._wrenches):
                if ns in self._twists:
                    pair = (ns, ns)
                    break
                if tol > 0:
                    near = min(self._twists, key=lambda k: abs(k - ns))
                    if abs(near - ns) <= tol:
                        pair = (ns, near)
                        break
            if pair is None:
                return
            wrench, twist = self._wrenches.pop(pair[0]), self._twists.pop(pair[1])
            self._drop_older_than(pair[0] - tol)
            self._enqueue(wrench, twist)

    def _drop_older_than(self, ns: int) -> None:
        """Answer the samples older than ``ns`` that found no partner: a later pair has
        formed, so theirs will not come (they are in a recording all the same)."""
        tol = float(self.get_parameter('sync_tolerance').value)
        for name, other, buf in (
            ('wrench', 'twist', self._wrenches),
            ('twist', 'wrench', self._twists),
        ):
            for k in [k for k in buf if k < ns]:
                del buf[k]
                self._answer_error(
                    k,
                    f'unpaired {name}: no {other} within sync_tolerance = {tol:g} s of its '
                    f'stamp before the pair at {ns} ns; not solved',
                    time.perf_counter(),
                )

    # --- one step --------------------------------------------------------------------

    def process(self, wrench: Any, twist: Any, lag: float = 0.0) -> None:
        """Solve the step of one paired sample and publish its answers (the worker's job;
        ``lag`` is the time the sample waited, s)."""
        ns = convert.stamp_ns(wrench.header.stamp)
        P = self.solver.parameters
        start = time.perf_counter()
        first_dt = float(self.get_parameter('first_dt').value)
        gap = math.nan if self._last_ns is None else (ns - self._last_ns) / 1e9
        dropout = gap > float(self.get_parameter('max_dt').value)
        dt = first_dt if self._last_ns is None or dropout else gap
        N_ref = omega = np.full(3, math.nan)
        try:
            sample = convert.sample_from_messages(
                wrench, twist, str(self.get_parameter('input_frame').value)
            )
            max_load = float(self.get_parameter('max_load').value)
            if float(np.linalg.norm(sample.force)) > max_load:
                msg = (
                    f'|wrench.force| = {np.linalg.norm(sample.force):.1f} N at stamp {ns} ns is '
                    f'above max_load = {max_load:g} N: not solved'
                )
                raise HipMehlError(msg)
            N_ref = hip_to_cup(sample.force, P.inclination, P.anteversion)
            omega = hip_to_cup(sample.omega, P.inclination, P.anteversion)
            if self._last_ns is not None and ns <= self._last_ns:
                msg = f'stamp {ns} ns does not follow the previous sample ({self._last_ns} ns)'
                raise HipMehlError(msg)
            result = self.solver.step(load=N_ref, omega=omega, dt=dt, after_gap=dropout)
        except (HipMehlError, SolverError) as exc:
            self._answer_error(ns, f'{type(exc).__name__}: {exc}', start, N_ref, omega, dt)
            return
        self._last_ns = ns
        self.steps += 1
        note = 'converged'
        if dropout:
            note = (
                f'converged; {gap:.3f} s since the previous sample is more than max_dt: a '
                f'dropout, so this step took dt = first_dt = {first_dt:g} s and the wear of '
                'the gap is not counted'
            )
            self.get_logger().warning(f'sample at {ns} ns: {note}')
        elapsed = time.perf_counter() - start
        rtf = self._pace.update(elapsed, gap)
        if self._pace.crossed(rtf) and self._live:
            self.get_logger().warning(
                f'real_time_factor {rtf:.2f}: the last samples took {rtf:.2f} times the '
                "stream's sample period to solve; the node falls behind and queues samples "
                '(none is dropped up to max_backlog): a coarser grid or fewer substeps keeps up'
            )
        period = float(self.get_parameter('cycle_period').value)
        annual = self._wear.update(ns / 1e9, result.wear_volume, period)
        self.annual_rate = annual
        walking = self._walking.update(
            dt,
            float(np.linalg.norm(omega)),
            result.wear_volume,
            period,
            float(self.get_parameter('rest_omega').value),
            float(self.get_parameter('rest_duration').value),
        )
        g = self.solver.grid
        self._pub['/mehl/eccentricity'].publish(
            convert.eccentricity_message(ns, result.eccentricity)
        )
        self._pub['/mehl/pressure'].publish(
            convert.pressure_message(ns, result, g.theta, g.phi, P.cup_radius)
        )
        self._pub['/mehl/wear'].publish(
            convert.wear_message(ns, result, annual, walking, self._walking.activity.rests)
        )
        self._pub[STATE_TOPIC].publish(
            convert.state_message(
                ns, load_reference=N_ref, omega=omega, dt=dt, step_time=elapsed, result=result
            )
        )
        self._pub['/diagnostics'].publish(
            convert.diagnostics_message(
                ns,
                'hip_mehl: step',
                1 if dropout else 0,
                note,
                {
                    'p_max_MPa': f'{result.p_max / 1e6:.4f}',
                    'h_min_nm': f'{result.h_min * 1e9:.2f}',
                    'iterations': str(result.iterations),
                    'substeps': str(result.substeps),
                    'retries': str(result.retries),
                    'step_time_s': f'{elapsed:.4f}',
                    'regime': 'full-film' if result.full_film else 'mixed',
                    'backlog': str(self.backlog),
                    'lag_s': f'{lag:.3f}',
                    'real_time_factor': f'{rtf:.3f}',
                },
            )
        )
        self._publish_views(ns, result, N_ref, annual, walking)
        if lag > BEHIND_WARNING_S and time.monotonic() - self._warned_at > WARNING_INTERVAL_S:
            self._warned_at = time.monotonic()
            self.get_logger().warning(
                f'the solver is {lag:.1f} s behind the input stream ({self.backlog} samples '
                f'queued, {elapsed:.3f} s per step): samples are queued, none is dropped up '
                'to max_backlog'
            )
        # last: the checkpoint then holds this step's wear history, and its write is not
        # counted in the step time
        if self.steps - self._saved_steps >= int(self.get_parameter('checkpoint_every').value):
            self._save_checkpoint()

    def _answer_error(
        self,
        ns: int,
        error: str,
        start: float,
        N_ref: Any = None,
        omega: Any = None,
        dt: float = math.nan,
    ) -> None:
        """Publish the failed answer of the sample at ``ns``: /mehl/state and /diagnostics."""
        nan3 = np.full(3, math.nan)
        with self._wake:
            self.failures += 1
        self.get_logger().error(f'sample at {ns} ns: {error}')
        self._pub[STATE_TOPIC].publish(
            convert.state_message(
                ns,
                load_reference=nan3 if N_ref is None else N_ref,
                omega=nan3 if omega is None else omega,
                dt=dt,
                step_time=time.perf_counter() - start if start else 0.0,
                error=error,
                eccentricity=self.solver.state.eccentricity,
            )
        )
        self._pub['/diagnostics'].publish(
            convert.diagnostics_message(ns, 'hip_mehl: step', 2, error, {'stamp_ns': str(ns)})
        )
