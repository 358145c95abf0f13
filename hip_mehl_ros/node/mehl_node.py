"""The MEHL node: one solver step per paired wrench/twist sample.

Subscribes ``/hip/wrench`` and ``/hip/twist`` (hip frame), pairs them by header stamp (exact,
or nearest within ``sync_tolerance``), takes dt from the stamps, and publishes for every
sample, stamped with the sample's stamp: ``/mehl/state`` (also when the step fails, with
``converged = false`` and the reason) and ``/diagnostics``; for converged steps also
``/mehl/eccentricity``, ``/mehl/pressure`` and ``/mehl/wear``. ``/mehl/config`` (latched)
carries the solver parameters as JSON.

The subscription callbacks only pair the samples (:mod:`~hip_mehl_ros.node.pairing`) and
queue them (:mod:`~hip_mehl_ros.node.inbox`); a worker thread solves them in stamp order and
publishes the answers (:mod:`~hip_mehl_ros.node.answers`); with the solver in a process of
its own it hands the next queued sample to the solver before it publishes the last answer,
so that the two run at once. So the executor keeps taking
messages off the middleware while a step runs: a solver slower than the input stream builds
a backlog in the node (reported on ``/diagnostics`` as ``backlog`` and ``lag_s``, and
logged), instead of overflowing the subscriptions' keep-last queues, where samples would be
lost without a word, and a recorder in the same executor keeps recording every input. Past
``max_backlog`` queued samples a new sample is answered at once with an error (it is still
in a recording's inputs).
"""

from __future__ import annotations

import math
import threading
import time
import traceback
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node

from hip_mehl_ros import convert
from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.node import checkpoint
from hip_mehl_ros.node.answers import Answers, Step
from hip_mehl_ros.node.inbox import Inbox, Pending
from hip_mehl_ros.node.pairing import Pair, StampPairing
from hip_mehl_ros.node.parameters import (
    NODE_DEFAULTS,
    SOLVER_FIELDS,
    check,
    declare,
    unknown_parameter,
)
from hip_mehl_ros.node.solver_process import SolverProcess
from hip_mehl_ros.node.stepping import Settings, Started, Stepper, Unsolved, overlapped
from hip_mehl_ros.topics import INPUT_DEPTH, RECORDER_NAME, TWIST_TYPE, WRENCH_TYPE, reliable
from solver import ParameterError, Parameters, Solver

if TYPE_CHECKING:
    import numpy as np
    from geometry_msgs.msg import TwistStamped, WrenchStamped
    from numpy.typing import NDArray
    from rclpy.context import Context
    from rclpy.executors import Executor
    from rclpy.parameter import Parameter

    from hip_mehl_ros.node.live_view import LiveView

BEHIND_WARNING_S = 1.0
"""Lag (s) between a sample's arrival and its step above which the node warns (at most
every :data:`WARNING_INTERVAL_S`)."""
WARNING_INTERVAL_S = 10.0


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
        context: Context | None = None,
        parameter_overrides: list[Parameter] | None = None,
        name: str = 'hip_mehl',
        hold: bool = False,
        live: bool = True,
    ) -> None:
        super().__init__(name, context=context, parameter_overrides=parameter_overrides or [])
        declare(self)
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
        self._pairing = StampPairing()
        self._stream = Stepper(self.solver)
        self.annual_rate = math.nan
        """The last projected annual wear rate published on /mehl/wear, mm^3/year."""
        self.failures = 0
        self._failures_lock = threading.Lock()
        self.last_lag = 0.0
        """How long the last solved sample waited for the solver, s."""
        self._live = live
        """Whether the node serves a live stream (a replay paces itself and says so)."""
        self._inbox = Inbox(hold)
        self._step_lock = threading.Lock()
        """Held by a step; parameter changes wait for it."""
        self._warned_at = -math.inf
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
        for kind, topic, callback in (
            (WRENCH_TYPE, 'wrench_topic', self._on_wrench),
            (TWIST_TYPE, 'twist_topic', self._on_twist),
        ):
            self.create_subscription(
                convert.message_class(kind),
                self.get_parameter(topic).value,
                callback,
                reliable(max(depth, INPUT_DEPTH)),
            )
        self._answers = Answers(self, depth, bool(self.get_parameter('pressure_image').value))
        self.live_view: LiveView | None = None
        port = int(self.get_parameter('foxglove_port').value)
        if port >= 0:
            from hip_mehl_ros.node.live_view import LiveView

            P = self.solver.parameters
            self.live_view = LiveView(port, self.solver.grid.r_hat, P.cup_radius, P.clearance)
            self.get_logger().info(f'live view: Foxglove WebSocket at {self.live_view.url}')
        self._answers.config(self.config())
        self._worker.start()

    def wait_for_subscribers(
        self, executor: Executor, timeout: float, subscriber: str = RECORDER_NAME
    ) -> None:
        """Spin ``executor`` until the node ``subscriber`` (a recorder in another process)
        subscribes every output topic and every subscriber seen is matched, so that no
        answer is published before it listens (another subscriber of a topic, a viewer,
        does not stand in for it); then :meth:`release` the worker. Samples that come in the
        meantime are queued."""
        end = time.monotonic() + timeout
        while missing := self._answers.not_listening(self, subscriber):
            if time.monotonic() > end:
                msg = f'{subscriber} did not subscribe {", ".join(missing)} within {timeout:g} s'
                raise HipMehlError(msg)
            executor.spin_once(timeout_sec=0.05)
        self.release()

    def release(self) -> None:
        """Let the worker solve the queued samples and the ones to come (see ``hold``)."""
        self._inbox.release()

    # --- worker --------------------------------------------------------------------

    @property
    def backlog(self) -> int:
        """Paired samples waiting for the solver."""
        return len(self._inbox)

    @property
    def max_backlog_seen(self) -> int:
        """The longest queue of samples waiting for the solver so far."""
        return self._inbox.longest

    def close(self) -> None:
        """Stop the worker after the step in progress and write the checkpoint, if any;
        samples still queued are logged. Once; later calls do nothing."""
        left = self._inbox.stop()
        if left is None:
            return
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

    def _enqueue(self, wrench: WrenchStamped, twist: TwistStamped) -> None:
        why = self._inbox.put(wrench, twist, int(self.get_parameter('max_backlog').value))
        if why is None:
            return
        ns = convert.stamp_ns(wrench.header.stamp)
        error = (
            f'HipMehlError: {why}; the sample at {ns} ns is not solved (a recording has it '
            'as an input)'
        )
        self._answer_error(ns, error, time.perf_counter())

    def _work(self) -> None:
        """Solve the queue in order. With the solver in a process of its own, the next
        queued sample is handed to it before the last answer is published
        (:func:`~hip_mehl_ros.node.stepping.overlapped`): its solve and that publishing run
        at once."""
        poll = self._inbox.poll if isinstance(self.solver, SolverProcess) else lambda: None
        if isinstance(self.solver, SolverProcess):
            try:  # its start is not the first sample's step time
                self.solver.started()
            except Exception as exc:  # the first sample says it again, and is answered
                self.get_logger().error(f'the solver process did not start: {exc}')
        overlapped(self._inbox.take, poll, self._begin, self._end, self._publish)

    def _begin(self, item: Pending) -> tuple[Pending, Started | Unsolved | Exception]:
        """Begin the step of ``item`` (:meth:`Stepper.begin`), holding the step lock until
        :meth:`_end`; a bug is kept as the exception, answered by :meth:`_publish`."""
        lag = time.monotonic() - item.arrived
        self.last_lag = lag
        self._step_lock.acquire()
        try:
            started = self._stream.begin(
                item.wrench, item.twist, self._settings(), lag, self.backlog
            )
        except Exception as exc:
            return item, exc
        return item, started

    def _end(
        self, begun: tuple[Pending, Started | Unsolved | Exception]
    ) -> tuple[Pending, Step | Unsolved | Exception]:
        """Take the answer of a step begun by :meth:`_begin` and release the step lock."""
        item, started = begun
        try:
            if isinstance(started, Started):
                return item, self._stream.end(started, self._settings())
            return item, started
        except Exception as exc:
            return item, exc
        finally:
            self._step_lock.release()

    def _publish(self, done: tuple[Pending, Step | Unsolved | Exception]) -> None:
        """Publish an answer of :meth:`_end`; a bug must not stop the node: it is logged and
        answered as an internal error."""
        item, step = done
        ns = convert.stamp_ns(item.wrench.header.stamp)
        try:
            if isinstance(step, Exception):
                raise step
            self._answer(ns, step)
        except Exception as exc:
            self.get_logger().error(traceback.format_exc())
            self._answer_error(ns, f'internal error: {type(exc).__name__}: {exc}', 0.0)

    # --- checkpoint ------------------------------------------------------------------

    @property
    def steps(self) -> int:
        """Samples solved so far (a resumed node counts its checkpoint's)."""
        return self._stream.steps

    def _resume(self, cp: checkpoint.Checkpoint) -> None:
        """Continue from a checkpoint written with the same solver parameters."""
        self._stream.resume(cp, self._checkpoint)
        self._saved_steps = cp.steps
        self.resumed = cp
        self.get_logger().info(
            f'resumed from {self._checkpoint}: {cp.steps} steps, last sample at {cp.last_ns} ns'
        )

    def _save_checkpoint(self) -> None:
        """Write the checkpoint (a failure is logged; the node goes on)."""
        if self._checkpoint is None:
            return
        cp = self._stream.checkpoint(self.config())
        try:
            checkpoint.rotate(self._checkpoint, int(self.get_parameter('checkpoint_keep').value))
            checkpoint.save(self._checkpoint, cp)
        except OSError as exc:
            self.get_logger().error(f'{self._checkpoint}: checkpoint not written ({exc})')
            return
        self._saved_steps = self.steps

    # --- parameters ------------------------------------------------------------------

    def _solver_parameters(self, changes: dict[str, Any]) -> Parameters:
        values = {k: self.get_parameter(k).value for k in SOLVER_FIELDS}
        values.update({k: v for k, v in changes.items() if k in SOLVER_FIELDS})
        return Parameters(**values)

    def set_parameters_atomically(self, parameter_list: list[Parameter]) -> SetParametersResult:
        """As rclpy's, but a name the node does not declare (``ros2 param set`` with a
        typo) is refused with a reason that names it and the closest declared names."""
        for p in parameter_list:
            if not self.has_parameter(p.name):
                return SetParametersResult(successful=False, reason=unknown_parameter(p.name))
        return super().set_parameters_atomically(parameter_list)

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        changes = {p.name: p.value for p in params}
        reason = check(changes)
        if reason is not None:
            return SetParametersResult(successful=False, reason=reason)
        if any(k in SOLVER_FIELDS for k in changes):
            try:
                new = self._solver_parameters(changes)
            except (ParameterError, TypeError) as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            with self._step_lock:
                self.solver.parameters = new
            self._answers.config(self.config(new))
        return SetParametersResult(successful=True)

    def config(self, P: Parameters | None = None) -> dict[str, Any]:
        """Solver and node parameters (what reproduces a run)."""
        P = P or self.solver.parameters
        node = {k: self.get_parameter(k).value for k in NODE_DEFAULTS}
        frames = {'input': str(self.get_parameter('input_frame').value), 'output': 'cup'}
        return {'solver': P.to_dict(), 'node': node, 'frames': frames}

    # --- input -----------------------------------------------------------------------

    def _on_wrench(self, m: WrenchStamped) -> None:
        self._pair('wrench', m)

    def _on_twist(self, m: TwistStamped) -> None:
        self._pair('twist', m)

    def _pair(self, kind: str, m: WrenchStamped | TwistStamped) -> None:
        tol = float(self.get_parameter('sync_tolerance').value)
        for event in self._pairing.add(kind, convert.stamp_ns(m.header.stamp), m, tol):
            if isinstance(event, Pair):
                self._enqueue(event.wrench, event.twist)
            else:
                self._answer_error(event.ns, event.reason, time.perf_counter())

    # --- one step --------------------------------------------------------------------

    def _settings(self) -> Settings:
        value = lambda name: self.get_parameter(name).value
        return Settings(
            float(value('first_dt')),
            float(value('max_dt')),
            str(value('input_frame')),
            float(value('max_load')),
            float(value('cycle_period')),
            float(value('rest_omega')),
            float(value('rest_duration')),
        )

    def process(self, wrench: WrenchStamped, twist: TwistStamped, lag: float = 0.0) -> None:
        """Solve the step of one paired sample and publish its answers, one after the other
        (``lag`` is the time the sample waited, s); the worker overlaps them (:meth:`_work`)."""
        ns = convert.stamp_ns(wrench.header.stamp)
        with self._step_lock:
            step = self._stream.solve(wrench, twist, self._settings(), lag, self.backlog)
        self._answer(ns, step)

    def _answer(self, ns: int, step: Step | Unsolved) -> None:
        """Publish the answer of the sample at ``ns`` (solved, or not), with what follows a
        step: the warnings, the views, the checkpoint."""
        if isinstance(step, Unsolved):
            self._answer_error(ns, step.error, step.start, step.N_ref, step.omega, step.dt)
            return
        self.annual_rate = step.annual
        if step.dropout:
            self.get_logger().warning(f'sample at {ns} ns: {step.note}')
        rtf = step.real_time_factor
        if self._stream.pace.crossed(rtf) and self._live:
            self.get_logger().warning(
                f'real_time_factor {rtf:.2f}: the last samples took {rtf:.2f} times the '
                "stream's sample period to solve; the node falls behind and queues samples "
                '(none is dropped up to max_backlog): a coarser grid or fewer substeps keeps up'
            )
        g, P = self.solver.grid, self.solver.parameters
        self._answers.converged(step, g.theta, g.phi, P.cup_radius)
        try:
            view = str(self.get_parameter('view_field').value)
            self._answers.views(step, self.live_view, view)
        except Exception as exc:
            self.get_logger().error(f'sample at {ns} ns: live view not sent ({exc})')
        lag = step.lag
        if lag > BEHIND_WARNING_S and time.monotonic() - self._warned_at > WARNING_INTERVAL_S:
            self._warned_at = time.monotonic()
            self.get_logger().warning(
                f'the solver is {lag:.1f} s behind the input stream ({self.backlog} samples '
                f'queued, {step.elapsed:.3f} s per step): samples are queued, none is dropped '
                'up to max_backlog'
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
        N_ref: NDArray[np.float64] | None = None,
        omega: NDArray[np.float64] | None = None,
        dt: float = math.nan,
    ) -> None:
        """Publish the failed answer of the sample at ``ns``: /mehl/state and /diagnostics."""
        with self._failures_lock:
            self.failures += 1
        self.get_logger().error(f'sample at {ns} ns: {error}')
        self._answers.failed(ns, error, self.solver.state.eccentricity, start, N_ref, omega, dt)
