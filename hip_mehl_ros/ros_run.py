"""``ros2 run hip_mehl_ros node|replay|periodic``: the ``hip-mehl`` commands as ROS 2
executables. Arguments after ``--ros-args`` (``-p name:=value``, remappings, ``-r __ns:=``)
go to rclpy, the rest to the command: ``ros2 run hip_mehl_ros node --record out --ros-args
-p substeps:=4`` is ``hip-mehl node --record out --param substeps=4``."""

from __future__ import annotations

import sys

from hip_mehl_ros import session
from hip_mehl_ros.cli import main


def _run(command: str) -> int:
    argv = sys.argv[1:]
    if '--ros-args' in argv:
        i = argv.index('--ros-args')
        ours, ros = argv[:i], argv[i:]
        if '--' in ros:  # the end of the ROS arguments
            j = ros.index('--')
            ours, ros = ours + ros[j + 1 :], ros[:j]
        session.ROS_ARGUMENTS[:] = ros
        argv = ours
    return main([command, *argv])


def node() -> int:
    return _run('node')


def replay() -> int:
    return _run('replay')


def periodic() -> int:
    return _run('periodic')
