"""The hip-mehl node, optionally with its recorder (``record:=DIR``).

    ros2 launch hip_mehl_ros node.launch.py record:=results/live substeps:=2

Launch arguments: the grid and time step of the node (``n_theta``, ``n_phi``,
``grid_grading``, ``substeps``, ``time_scheme``), ``record`` (a directory: record every
input and output there; empty: no recording), ``checkpoint`` and ``start_state`` (files, see
``hip-mehl node --help``). Any other parameter: ``--ros-args -p name:=value`` on the
executable, or a parameters file.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

SETTING = {
    'n_theta': '41',
    'n_phi': '41',
    'grid_grading': '2.0',
    'substeps': '2',
    'time_scheme': 'euler',
}
FILES = ('record', 'checkpoint', 'start_state')


def _node(context, *_):  # type: ignore[no-untyped-def]
    value = {k: LaunchConfiguration(k).perform(context) for k in (*SETTING, *FILES)}
    arguments: list[str] = []
    for name in FILES:
        if value[name]:
            arguments += [f'--{name.replace("_", "-")}', value[name]]
    parameters = {
        'n_theta': int(value['n_theta']),
        'n_phi': int(value['n_phi']),
        'grid_grading': float(value['grid_grading']),
        'substeps': int(value['substeps']),
        'time_scheme': value['time_scheme'],
    }
    return [
        Node(
            package='hip_mehl_ros',
            executable='node',
            name='hip_mehl',
            arguments=arguments,
            parameters=[parameters],
            output='screen',
        )
    ]


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription(
        [DeclareLaunchArgument(k, default_value=v) for k, v in SETTING.items()]
        + [DeclareLaunchArgument(k, default_value='') for k in FILES]
        + [OpaqueFunction(function=_node)]
    )
