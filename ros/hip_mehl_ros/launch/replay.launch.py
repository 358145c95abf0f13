"""Replay a gait bag through a fresh node and record the results.

    ros2 launch hip_mehl_ros replay.launch.py bag:=bags/subject01-1cycle rate:=1

Launch arguments: ``bag`` (required), ``out`` (results directory; default
results/<bag>-<time>), ``rate`` (times the recorded speed; empty: as fast as the node
answers), ``grid`` (``41x41:graded=2``), ``start_state`` (a file of ``hip-mehl periodic
--save-state``).
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

OPTIONS = ('out', 'rate', 'grid', 'start_state')


def _replay(context, *_):  # type: ignore[no-untyped-def]
    arguments = [LaunchConfiguration('bag').perform(context)]
    for name in OPTIONS:
        value = LaunchConfiguration(name).perform(context)
        if value:
            arguments += [f'--{name.replace("_", "-")}', value]
    return [Node(package='hip_mehl_ros', executable='replay', arguments=arguments, output='screen')]


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription(
        [DeclareLaunchArgument('bag', description='an input bag (a rosbag2 directory)')]
        + [DeclareLaunchArgument(k, default_value='') for k in OPTIONS]
        + [OpaqueFunction(function=_replay)]
    )
