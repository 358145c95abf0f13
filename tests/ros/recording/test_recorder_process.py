"""The recorder: what it says of the sources it matched, what it takes before it closes, and
what it counts of the answers whose inputs it missed."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rclpy

from hip_mehl_ros import convert
from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.recording import bags
from hip_mehl_ros.recording.recorder import Recorder, recorded_topics
from hip_mehl_ros.recording.recorder_process import RecorderProcess
from hip_mehl_ros.topics import WRENCH_TOPIC, durable, reliable


def _until_matched(recorder: RecorderProcess, topics: tuple[str, ...], timeout: float) -> None:
    end = time.monotonic() + timeout
    while not all(recorder.publisher_counts()[t] >= 1 for t in topics):
        assert time.monotonic() < end, 'the recorder did not match the publishers'
        time.sleep(0.02)


def test_messages_no_executor_delivered_are_taken_before_the_bag_closes(
    context: Any, tmp_path: Path
) -> None:
    from geometry_msgs.msg import WrenchStamped

    recorder = Recorder(tmp_path / 'rec', recorded_topics(100), context=context)
    node = rclpy.create_node('recorder_source', context=context)
    try:
        wrench = node.create_publisher(WrenchStamped, WRENCH_TOPIC, reliable(100))
        end = time.monotonic() + 30.0
        while wrench.get_subscription_count() < 1 or recorder.publisher_counts()[WRENCH_TOPIC] < 1:
            assert time.monotonic() < end, 'no match'
            time.sleep(0.02)
        for k in range(20):
            w, _ = convert.input_messages(
                convert.Sample(k * 10_000_000, np.array([0.0, 1000.0, 0.0]), np.zeros(3))
            )
            wrench.publish(w)
        assert wrench.wait_for_all_acked(rclpy.duration.Duration(seconds=10))
        assert recorder.counts[WRENCH_TOPIC] == 0  # nothing spun: none delivered
        assert recorder.take_pending() == 20 and recorder.take_pending() == 0
        recorder.close()
    finally:
        node.destroy_node()
        recorder.destroy_node()
    stamps = [m['header']['stamp']['nanosec'] for _, m in bags.echo(tmp_path / 'rec', WRENCH_TOPIC)]
    assert stamps == [k * 10_000_000 for k in range(20)]


def test_durable_inputs_are_recorded_from_a_source_that_published_before_the_recorder_began(
    context: Any, tmp_path: Path
) -> None:
    from geometry_msgs.msg import WrenchStamped

    node = rclpy.create_node('recorder_source', context=context)
    try:
        wrench = node.create_publisher(WrenchStamped, WRENCH_TOPIC, durable(100))
        for k in range(20):  # nobody listens yet
            w, _ = convert.input_messages(
                convert.Sample(k * 10_000_000, np.array([0.0, 1000.0, 0.0]), np.zeros(3))
            )
            wrench.publish(w)
        recorder = RecorderProcess(tmp_path / 'rec', 100, {}, durable_inputs=True)
        try:
            _until_matched(recorder, (WRENCH_TOPIC,), 30.0)
            end = time.monotonic() + 30.0
            while wrench.get_subscription_count() < 1:
                assert time.monotonic() < end, 'no match'
                time.sleep(0.02)
            assert wrench.wait_for_all_acked(rclpy.duration.Duration(seconds=10))
        finally:
            recorder.close()
    finally:
        node.destroy_node()
    stamps = [m['header']['stamp']['nanosec'] for _, m in bags.echo(tmp_path / 'rec', WRENCH_TOPIC)]
    assert stamps == [k * 10_000_000 for k in range(20)]
    with pytest.raises(HipMehlError, match='recording process is not running'):
        recorder.publisher_counts()


def test_answers_whose_inputs_the_recorder_missed_are_counted_in_the_bag(
    context: Any, tmp_path: Path
) -> None:
    from geometry_msgs.msg import WrenchStamped

    from hip_mehl_ros.convert import message_class
    from hip_mehl_ros.topics import STATE_TOPIC

    State = message_class('hip_mehl_msgs/msg/State')
    recorder = Recorder(tmp_path / 'rec', recorded_topics(100), context=context)
    node = rclpy.create_node('recorder_source', context=context)
    try:
        wrench = node.create_publisher(WrenchStamped, WRENCH_TOPIC, reliable(100))
        state = node.create_publisher(State, STATE_TOPIC, reliable(100))
        end = time.monotonic() + 30.0
        while (
            min(wrench.get_subscription_count(), state.get_subscription_count()) < 1
            or min(recorder.publisher_counts()[t] for t in (WRENCH_TOPIC, STATE_TOPIC)) < 1
        ):
            assert time.monotonic() < end, 'no match'
            time.sleep(0.02)
        for k in range(5):  # answers of samples 0-4, inputs of 2-4 only
            if k >= 2:
                w, _ = convert.input_messages(
                    convert.Sample(k * 10_000_000, np.array([0.0, 1000.0, 0.0]), np.zeros(3))
                )
                wrench.publish(w)
            answer = State()
            answer.header.stamp.nanosec = k * 10_000_000
            state.publish(answer)
        for pub in (wrench, state):
            assert pub.wait_for_all_acked(rclpy.duration.Duration(seconds=10))
        assert recorder.take_pending() == 8
        recorder.close()
    finally:
        node.destroy_node()
        recorder.destroy_node()
    assert recorder.answers_without_input == 2
    assert bags.info(tmp_path / 'rec')['custom_data']['hip_mehl.answers_without_input'] == '2'


def test_the_check_of_answers_against_inputs_keeps_a_bounded_window(
    context: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from geometry_msgs.msg import WrenchStamped
    from rclpy.serialization import serialize_message

    from hip_mehl_ros.convert import message_class
    from hip_mehl_ros.recording import recorder as recorder_module
    from hip_mehl_ros.topics import STATE_TOPIC

    monkeypatch.setattr(recorder_module, 'CHECK_WINDOW', 10)
    State = message_class('hip_mehl_msgs/msg/State')
    recorder = Recorder(tmp_path / 'rec', recorded_topics(100), context=context)
    try:
        lost = {5, 50, 95}
        for k in range(100):  # each input a few samples before its answer, as a backlog
            if k not in lost:
                w = WrenchStamped()
                w.header.stamp.nanosec = k * 1_000_000
                recorder._writes[WRENCH_TOPIC](serialize_message(w))
            if k >= 3:
                answer = State()
                answer.header.stamp.nanosec = (k - 3) * 1_000_000
                recorder._writes[STATE_TOPIC](serialize_message(answer))
            assert len(recorder._input_stamps) <= 40 and len(recorder._answer_stamps) <= 10
        for k in range(97, 100):
            answer = State()
            answer.header.stamp.nanosec = k * 1_000_000
            recorder._writes[STATE_TOPIC](serialize_message(answer))
        recorder.close()
    finally:
        recorder.destroy_node()
    assert recorder.answers_without_input == 3
