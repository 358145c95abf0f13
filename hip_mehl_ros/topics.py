"""The topics of a run: their names, message types and QoS profiles, in one place for the
node, the recorder, the player and the bridge.

The node subscribes the two input topics (hip frame) and publishes the outputs; a recorder
(:data:`RECORDER_NAME`) records all of them. Every topic is reliable and keep-last, deep
enough for lossless replay with flow control; ``/mehl/config`` is latched.
"""

from __future__ import annotations

from typing import Any

WRENCH_TOPIC = '/hip/wrench'
TWIST_TOPIC = '/hip/twist'
WRENCH_TYPE = 'geometry_msgs/msg/WrenchStamped'
TWIST_TYPE = 'geometry_msgs/msg/TwistStamped'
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
"""Every output of the node but the optional image preview, with its message type."""
INPUT_DEPTH = 10_000
"""Keep-last depth of the input subscriptions (and of a recorder's): the samples the
middleware holds for each input topic while the callbacks wait, 10 s at 1 kHz (a few MB;
the node's ``qos_depth`` sets the outputs')."""
RECORDER_NAME = 'hip_mehl_recorder'
"""The node name of a run's recorder (the node waits for it to subscribe before it
answers, when told to hold)."""


def reliable(depth: int) -> Any:
    """Reliable, keep-last ``depth`` (deep enough for lossless replay with flow control):
    an ``rclpy.qos.QoSProfile`` (rclpy is imported here, not with the module)."""
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        depth=depth, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST
    )


def durable(depth: int) -> Any:
    """Reliable, transient-local, keep-last ``depth``: a subscriber that matches the
    publisher late still gets the last ``depth`` messages (both ends must be durable)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE,
        history=HistoryPolicy.KEEP_LAST,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )


def latched() -> Any:
    """Reliable, transient-local depth 1: late subscribers get the last message."""
    return durable(1)
