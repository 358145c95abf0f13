"""The queue between the node's callbacks and its worker."""

from __future__ import annotations

import threading
import time

from hip_mehl_ros.node.inbox import Inbox


def test_samples_come_out_in_the_order_they_went_in() -> None:
    box = Inbox()
    for k in range(3):
        assert box.put(f'w{k}', f't{k}', limit=10) is None
    assert len(box) == 3 and box.longest == 3
    out = [box.take() for _ in range(3)]
    assert [(x.wrench, x.twist) for x in out if x is not None] == [
        ('w0', 't0'),
        ('w1', 't1'),
        ('w2', 't2'),
    ]
    assert all(x is not None and x.arrived <= time.monotonic() for x in out)


def test_past_the_limit_a_sample_is_refused_with_the_reason() -> None:
    box = Inbox()
    assert box.put('w', 't', limit=1) is None
    assert box.put('w', 't', limit=1) == '1 samples already wait for the solver (max_backlog)'
    assert len(box) == 1


def test_a_held_queue_gives_nothing_until_released() -> None:
    box = Inbox(hold=True)
    box.put('w', 't', limit=10)
    got: list[object] = []
    worker = threading.Thread(target=lambda: got.append(box.take()))
    worker.start()
    worker.join(0.2)
    assert worker.is_alive() and not got  # waits while held
    box.release()
    worker.join(5.0)
    assert not worker.is_alive() and got[0] is not None


def test_stop_wakes_the_worker_and_says_how_many_were_left() -> None:
    box = Inbox(hold=True)
    box.put('w', 't', limit=10)
    box.put('w', 't', limit=10)
    got: list[object] = []
    worker = threading.Thread(target=lambda: got.append(box.take()))
    worker.start()
    assert box.stop() == 2
    worker.join(5.0)
    assert got == [None]
    assert box.stop() is None  # once
    assert box.put('w', 't', limit=10) == 'the node is stopping'
