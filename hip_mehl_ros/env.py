"""Process environment for ROS 2: discovery on this host, a log directory that exists.

Called before the first ``rclpy.init()`` of every entry point; a user's own values win.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def ensure_ros_environment() -> None:
    """``setdefault`` ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and a usable ROS_LOG_DIR."""
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    log_dir = os.environ.get('ROS_LOG_DIR')
    if not log_dir:
        home = os.environ.get('HOME')
        base = (
            Path(home) / '.ros' / 'log'
            if home
            else Path(tempfile.gettempdir()) / 'hip-mehl-ros-log'
        )
        log_dir = str(base)
        os.environ['ROS_LOG_DIR'] = log_dir
    Path(log_dir).mkdir(parents=True, exist_ok=True)
