"""Test-wide settings: DDS discovery stays on this host, from the very first test.

Set before anything imports rclpy, so that every node a test creates discovers only on
loopback, logs into a directory that exists, and uses a domain of its own.
"""

from __future__ import annotations

import os
import tempfile

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_LOG_DIR', tempfile.mkdtemp(prefix='hip-mehl-ros-log-'))
os.environ.setdefault('ROS_DOMAIN_ID', str(10 + os.getpid() % 100))
