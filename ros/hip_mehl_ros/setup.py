"""colcon (ament_python) build of hip-mehl for a ROS 2 workspace: the packages of the
repository two levels up, with ``ros2 run hip_mehl_ros node|replay|periodic`` entry points
and the launch files. Outside a workspace, the repository's pyproject.toml is the build."""

from pathlib import Path

from setuptools import find_packages, setup

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
# setuptools wants package paths relative to this file: the repository root is ../..
ROOT_REL = '../..'

setup(
    name='hip_mehl_ros',
    version='0.1.0',
    packages=find_packages(str(ROOT), include=['solver*', 'hip_mehl_ros*']),
    package_dir={'': ROOT_REL},
    package_data={'solver.gait': ['data/opensim/*'], 'solver': ['profiles/*.toml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/hip_mehl_ros']),
        ('share/hip_mehl_ros', ['package.xml']),
        ('share/hip_mehl_ros/launch', ['launch/node.launch.py', 'launch/replay.launch.py']),
    ],
    zip_safe=False,
    entry_points={
        'console_scripts': [
            'node = hip_mehl_ros.ros_run:node',
            'replay = hip_mehl_ros.ros_run:replay',
            'periodic = hip_mehl_ros.ros_run:periodic',
            'hip-mehl = hip_mehl_ros.cli:main',
        ]
    },
)
