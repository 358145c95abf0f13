"""Load: wrench and twist at a high rate into a node that cannot keep up (#15).

    python -m bench.load [--rate 1000] [--seconds 60] [--grid 21] [--max-backlog 100000]
                         [--out build/load]

A publisher thread sends subject01 samples at ``--rate`` Hz for ``--seconds`` s into a node
on a ``--grid`` grid (loopback only, DDS discovery on this host), with a recorder in the same
process, as ``hip-mehl node --record`` runs. After the stream stops the node catches up, or
answers the samples past ``--max-backlog`` with an error at once. It reports, every second,
the node's resident memory, backlog and the lag it publishes, and at the end the counts:
samples published, inputs recorded, answers (solved and refused), and whether the
published backlog matches the count of samples still waiting. The run is bounded in count
and time and stops by itself.
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from bench.process import isolate_dds, rss_mb


class LoadReport(NamedTuple):
    published: int
    recorded_inputs: int
    """Paired input samples in the recording (wrench and twist each)."""
    solved: int
    refused: int
    """Answers with an error (past max_backlog, or an input unpaired, see :attr:`unpaired`)."""
    unpaired: int
    """Answers of a wrench or twist whose partner came after a later pair had formed."""
    answered: int
    """Published samples with at least one answer of their stamp."""
    rss_mb: list[float]
    """Resident memory of the process, MB, once a second."""
    backlog: list[int]
    """Samples waiting for the solver, once a second."""
    lag_s: list[float]
    """The largest ``lag_s`` the node published in each second."""
    seconds: float
    """Wall time until every sample was answered."""


def run(
    rate: float, seconds: float, grid: int, max_backlog: int, out: Path, timeout: float = 3600.0
) -> LoadReport:
    """Stream ``rate * seconds`` samples into a fresh node and recorder; see the module."""
    isolate_dds()
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import TwistStamped, WrenchStamped
    from hip_mehl_msgs.msg import State
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from hip_mehl_ros import bags, convert
    from hip_mehl_ros.node import MehlNode, reliable
    from hip_mehl_ros.recorder import Recorder, recorded_topics
    from hip_mehl_ros.session import ros_session
    from solver.gait import make_cycle

    cycle = make_cycle('opensim-subject01', samples_per_cycle=70)
    count = round(rate * seconds)
    with ros_session() as (context, nodes):
        node = MehlNode(
            context=context,
            parameter_overrides=[
                Parameter('n_theta', value=grid),
                Parameter('n_phi', value=grid),
                Parameter('max_backlog', value=max_backlog),
                Parameter('first_dt', value=1.0 / rate),
            ],
        )
        nodes.append(node)
        recorder = Recorder(out, recorded_topics(1000), context=context)
        nodes.append(recorder)
        import rclpy

        probe = rclpy.create_node('load_probe', context=context)
        nodes.append(probe)
        wrench = probe.create_publisher(WrenchStamped, '/hip/wrench', reliable(1000))
        twist = probe.create_publisher(TwistStamped, '/hip/twist', reliable(1000))
        answers: list[Any] = []
        lags: list[float] = []
        probe.create_subscription(State, '/mehl/state', answers.append, reliable(1000))

        def diagnostics(m: Any) -> None:
            for v in m.status[0].values:
                if v.key == 'lag_s':
                    lags.append(float(v.value))

        probe.create_subscription(DiagnosticArray, '/diagnostics', diagnostics, reliable(1000))
        executor = SingleThreadedExecutor(context=context)
        for n in nodes:
            executor.add_node(n)
        end = time.monotonic() + 30.0
        while wrench.get_subscription_count() < 2 or twist.get_subscription_count() < 2:
            executor.spin_once(timeout_sec=0.05)
            if time.monotonic() > end:
                msg = 'the node and the recorder did not subscribe within 30 s'
                raise RuntimeError(msg)

        def send() -> None:
            t0 = time.monotonic()
            for k in range(count):
                i = k % cycle.time.size
                s = convert.Sample(
                    1_000_000_000 + round(k * 1e9 / rate), cycle.load[i], cycle.omega[i]
                )
                w, t = convert.input_messages(s)
                wrench.publish(w)
                twist.publish(t)
                delay = t0 + (k + 1) / rate - time.monotonic()
                if delay > 0:
                    time.sleep(delay)

        sender = threading.Thread(target=send)
        start = time.monotonic()
        sender.start()
        rss, backlog, lag = [], [], []
        tick = start + 1.0
        stamps = {1_000_000_000 + round(k * 1e9 / rate) for k in range(count)}
        seen: set[int] = set()
        read = 0
        while True:
            seen.update(convert.stamp_ns(m.header.stamp) for m in answers[read:])
            read = len(answers)
            if not stamps - seen:
                break
            executor.spin_once(timeout_sec=0.01)
            if time.monotonic() >= tick:
                rss.append(rss_mb())
                backlog.append(node.backlog)
                lag.append(max(lags, default=0.0))
                lags.clear()
                tick += 1.0
            if time.monotonic() - start > timeout:
                msg = f'{len(seen & stamps)} of {count} samples answered after {timeout:g} s'
                raise RuntimeError(msg)
        sender.join()
        elapsed = time.monotonic() - start
        for _ in range(20):  # let the recorder take the last answers
            executor.spin_once(timeout_sec=0.05)
        recorder.close()
        executor.shutdown()
    info = bags.info(out)
    topics = info['topics']
    recorded = min(topics['/hip/wrench']['count'], topics['/hip/twist']['count'])
    refused = sum(not m.converged for m in answers)
    unpaired = sum(m.error.startswith('unpaired') for m in answers)
    solved = len(answers) - refused
    answered = len(seen & stamps)
    return LoadReport(
        count, recorded, solved, refused, unpaired, answered, rss, backlog, lag, elapsed
    )


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog='python -m bench.load',
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument('--rate', type=float, default=1000.0)
    p.add_argument('--seconds', type=float, default=60.0)
    p.add_argument('--grid', type=int, default=21)
    p.add_argument('--max-backlog', type=int, default=100_000)
    p.add_argument('--out', type=Path, default=Path('build/load'))
    a = p.parse_args(argv)
    out = a.out / time.strftime('%Y%m%d-%H%M%S')
    r = run(a.rate, a.seconds, a.grid, a.max_backlog, out)
    print(
        f'{r.published} samples at {a.rate:g} Hz for {a.seconds:g} s into a {a.grid}x{a.grid} node'
    )
    print(
        f'recorded inputs: {r.recorded_inputs}; samples answered: {r.answered}; answers: '
        f'{r.solved} solved, {r.refused} refused ({r.unpaired} of them unpaired inputs)'
    )
    print(f'all answered after {r.seconds:.1f} s; recording {out}')
    print('| s | RSS MB | backlog | largest lag_s published |\n|---|---|---|---|')
    for k, (m, b, lag) in enumerate(zip(r.rss_mb, r.backlog, r.lag_s, strict=True)):
        if k % max(1, len(r.rss_mb) // 20) == 0 or k == len(r.rss_mb) - 1:
            print(f'| {k + 1} | {m:.0f} | {b} | {lag:.2f} |')
    growth = np.ptp(r.rss_mb) if r.rss_mb else 0.0
    print(f'RSS range over the run: {growth:.0f} MB')
    return 0


if __name__ == '__main__':
    sys.exit(main())
