"""A :class:`solver.Solver` in a process of its own, behind the interface the node uses.

In one process, the node's subscription callbacks and its solver thread share one
interpreter lock: while a step computes, the callbacks wait for the lock, and at a sustained
1 kHz on a machine without a spare core the middleware's input queues overflow
(``python -m bench.load``). With the solver in a child process the node's worker thread
waits on a pipe, which releases the lock, and the callbacks run whenever the operating
system gives the node's process the CPU.

The parent keeps the state after every step (the child returns it with the answer, the cycle
predictor's memory only by the entries the step added, :func:`solver.predictor.since`, and
how many it holds, so that a step that empties it empties the parent's copy too), so a
child that dies (killed, out of memory) costs the sample in progress, answered with an
error, and nothing else: a new child is started from the state before that sample.

Each request is ``(operation, argument)`` on a :func:`multiprocessing.Pipe`; each reply is
``('ok', value)`` or ``('error', exception)``. A step can be sent (:meth:`SolverProcess.submit`)
and its answer taken later (:meth:`SolverProcess.collect`), so that the parent does other
work, the publishing of the last answer, while the child solves; one step at a time is in
flight, and nothing else is asked while it is. The parent side is not thread-safe: the node
calls it from its worker thread, and changes parameters under the node's step lock.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
import threading
import time
from typing import TYPE_CHECKING, Any

from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.node.stepping import Solving
from solver import Parameters, Solver, SolverError, SolverState, StepResult, predictor
from solver.grid import Grid

if TYPE_CHECKING:
    from multiprocessing.connection import Connection

START_TIMEOUT = 120.0
"""s for the child to import the solver, build its grid and load its compiled loops."""
POLL_S = 0.5
"""While it waits for an answer the parent checks this often (s) that the child lives."""


ENDED = 'ended'
"""The reply status of a request the child did not answer: it ended."""


def _serve(conn: Connection, parameters: Parameters) -> None:
    """The child: build the solver and send its state, then answer requests until
    ``stop`` or until the parent's end of the pipe closes (the parent is gone)."""
    # Ctrl-C is the parent's to handle; SIGTERM ends the child (it is how multiprocessing
    # ends a daemonic child when the parent exits)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        solver = Solver(parameters)
    except Exception as exc:
        conn.send(('error', exc))
        return
    conn.send(('ok', solver.state))
    known = -float('inf')  # the newest memory entry of the parent's state
    while True:
        try:
            op, arg = conn.recv()
        except (EOFError, OSError):
            return
        try:
            if op == 'step':
                result = solver.step(**arg)
                since = solver.state_since(known)
                value: Any = (result, since, solver.memory_entries)
                known = max(known, predictor.last_time(since))
            elif op == 'restore':
                solver.restore(arg)
                known = predictor.last_time(arg)
                value = None
            elif op == 'parameters':
                solver.parameters = arg
                value = None
            elif op == 'stop':
                conn.send(('ok', None))
                return
            else:
                msg = f'unknown request {op!r}'
                raise HipMehlError(msg)
        except Exception as exc:
            try:
                conn.send(('error', exc))
            except Exception:  # an exception that does not pickle: its text does
                conn.send(('error', RuntimeError(f'{type(exc).__name__}: {exc}')))
            continue
        conn.send(('ok', value))


class SolverProcess(Solving):
    """The node's :class:`solver.Solver`, run in a child process.

    It is a :class:`~hip_mehl_ros.node.stepping.Solving` (what the node uses of a solver),
    and has :meth:`submit` and :meth:`collect` to solve while the node publishes. Errors of
    the solver (a :class:`~solver.SolverError` such as a step that does not converge) reach
    the caller as they were raised in the child; the state is then as before the step.

    Parameters
    ----------
    parameters : solver.Parameters
        As for :class:`solver.Solver`; a solver of them is built here as well, for its grid
        (the parent needs its coordinates for the messages) and its first state, so that the
        child starts (imports the solver, loads its compiled loops: about a second and a half
        here) while the caller goes on: its first request waits for it.

    Raises
    ------
    solver.ParameterError
        ``parameters`` refused (by the solver built here).
    HipMehlError
        The child did not start (raised by the first request).
    """

    def __init__(self, parameters: Parameters) -> None:
        self._parameters = parameters
        here = Solver(parameters)
        self.grid: Grid = here.grid
        self.restarts = 0
        """Children started again after one died during a step."""
        self._closed = False
        self._in_flight = False
        self._sent: tuple[str, Any] | None = None
        """A reply known when the step was sent (the child was gone), else None."""
        self._ring = predictor.Ring()
        """The buffers the copy of the cycle predictor's memory grows in."""
        self._state: SolverState = here.state
        self._starting = False
        """A child is starting: its first reply (it has built its solver) is still to read."""
        self._start_lock = threading.Lock()
        self._spawn()

    def _spawn(self) -> None:
        """Start a child, without waiting for it (:meth:`started` waits)."""
        ctx = mp.get_context('spawn')
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(
            target=_serve, args=(child, self._parameters), name='hip_mehl-solver', daemon=True
        )
        self._proc.start()
        child.close()  # the child's end is the child's alone: its exit closes the pipe
        self._starting = True

    def started(self) -> None:
        """Wait for a starting child to have built its solver (at once when it has). Safe
        to call from any thread: the node's worker waits here before its first sample, so
        that the child's start is not in that sample's step time.

        Raises
        ------
        solver.ParameterError
            The child refused the parameters.
        HipMehlError
            It did not start.
        """
        with self._start_lock:
            if not self._starting:
                return
            self._starting = False
            status, value = self._reply(START_TIMEOUT)
            if status == 'error':
                self._proc.join(5.0)
                raise value
            if status == ENDED:
                msg = f'the solver process did not start (exit code {self._proc.exitcode})'
                raise HipMehlError(msg)

    def _start(self) -> None:
        """Start a child and wait for it."""
        self._spawn()
        self.started()

    def _reply(self, timeout: float = float('inf')) -> tuple[str, Any]:
        """The child's answer to the last request, or ``(ENDED, None)`` if it ended (or
        took longer than ``timeout`` s and was killed)."""
        end = time.monotonic() + timeout
        while not self._conn.poll(POLL_S):
            if not self._proc.is_alive():
                break
            if time.monotonic() > end:
                self._proc.kill()
                break
        try:
            status, value = self._conn.recv()
        except (EOFError, OSError):
            self._proc.join(5.0)
            return ENDED, None
        return status, value

    def _call(self, op: str, arg: Any = None) -> tuple[str, Any]:
        self.started()
        try:
            self._conn.send((op, arg))
        except OSError:  # a broken pipe: the child is gone
            self._proc.join(5.0)
            return ENDED, None
        return self._reply()

    def _ended(self, op: str) -> str:
        return f'the solver process ended (exit code {self._proc.exitcode}) during {op!r}'

    def step(self, **inputs: Any) -> StepResult:
        """:meth:`solver.Solver.step` in the child (same arguments, same result):
        :meth:`submit` and :meth:`collect`.

        Raises
        ------
        solver.SolverError
            As :meth:`solver.Solver.step` (bad input, no convergence): the state is as
            before the call.
        HipMehlError
            The child ended during the step (killed, or crashed); a new child continues
            from the state before the step.
        """
        self.submit(**inputs)
        return self.collect()

    def submit(self, **inputs: Any) -> None:
        """Send a step to the child and return at once; :meth:`collect` takes its answer.

        Raises
        ------
        HipMehlError
            A step is in flight already.
        """
        if self._in_flight:
            msg = 'a step is in flight: collect its answer before the next'
            raise HipMehlError(msg)
        self.started()
        self._in_flight = True
        try:
            self._conn.send(('step', inputs))
            self._sent = None
        except OSError:  # a broken pipe: the child is gone; collect says so
            self._proc.join(5.0)
            self._sent = (ENDED, None)

    def collect(self) -> StepResult:
        """The answer of the step :meth:`submit` sent (waits for it); raises as
        :meth:`step`."""
        if not self._in_flight:
            msg = 'no step in flight'
            raise HipMehlError(msg)
        status, value = self._reply() if self._sent is None else self._sent
        self._in_flight = False
        if status == ENDED:
            msg = self._ended('step')
            self.restarts += 1
            self._start()
            self._checked('restore', self._state)
            msg += '; a new solver process continues from the state before this sample'
            raise HipMehlError(msg)
        if status == 'error':
            if not isinstance(value, SolverError):  # a bug: the child's state may be half-way
                self._checked('restore', self._state)
            raise value
        result, new, entries = value
        state = predictor.merged(self._state, new, self._ring)
        if state.memory_t.size != entries:
            # the step emptied the memory (a forward step, or the rate predictor) and sent
            # all it holds now: the child's memory is what it sent
            state = new
        self._state = state
        return result  # type: ignore[no-any-return]

    def _checked(self, op: str, arg: Any) -> None:
        if self._in_flight:
            msg = f'{op!r} while a step is in flight'
            raise HipMehlError(msg)
        status, value = self._call(op, arg)
        if status == ENDED:
            raise HipMehlError(self._ended(op))
        if status == 'error':
            raise value

    @property
    def state(self) -> SolverState:
        """The state after the last step (a copy)."""
        return SolverState.from_arrays(self._state.to_arrays())

    def restore(self, state: SolverState) -> None:
        """Continue from ``state`` (checked by the child, as :meth:`solver.Solver.restore`
        checks it)."""
        self._checked('restore', state)
        self._state = SolverState.from_arrays(state.to_arrays())

    @property
    def parameters(self) -> Parameters:
        """The solver's parameters; set them to change them in the child (not the grid's)."""
        return self._parameters

    @parameters.setter
    def parameters(self, value: Parameters) -> None:
        self._checked('parameters', value)
        self._parameters = value

    @property
    def pid(self) -> int | None:
        """The child's process id."""
        return self._proc.pid

    def close(self, timeout: float = 10.0) -> None:
        """Stop the child (idempotent)."""
        if self._closed:
            return
        self._closed = True
        try:
            self.started()
        except Exception:  # a child that did not start has nothing to stop
            pass
        if self._proc.is_alive():
            try:
                self._conn.send(('stop', None))
                self._reply(timeout)
            except OSError:
                pass
        self._proc.join(timeout)
        if self._proc.is_alive():
            self._proc.kill()
            self._proc.join(timeout)
        self._conn.close()
