"""hip-mehl's ROS 2 side: node, player, recorder, bags, bridge and command line.

Importing this package keeps DDS discovery on this host (see :mod:`hip_mehl_ros.env`).
"""

from hip_mehl_ros.env import ensure_ros_environment

ensure_ros_environment()
