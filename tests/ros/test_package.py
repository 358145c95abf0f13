"""The ROS 2 package of hip_mehl_ros (ros/hip_mehl_ros): a valid format-3 package.xml that
names what the code imports, entry points for ros2 run, launch files that compile."""

from __future__ import annotations

import ast
import py_compile
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).parents[2]
PKG = ROOT / 'ros' / 'hip_mehl_ros'
ROSDEP = {
    'numpy': 'python3-numpy',
    'scipy': 'python3-scipy',
    'matplotlib': 'python3-matplotlib',
    'yaml': 'python3-yaml',
    'numba': 'python3-numba',
    'pyarrow': 'python3-pyarrow-pip',
    'dask': 'python3-dask-pip',
    'rosbags': 'python3-rosbags-pip',
    'mcap': 'python3-mcap-pip',
    'mcap_ros2': 'python3-mcap-ros2-support-pip',
    'foxglove': 'python3-foxglove-sdk-pip',
}
"""Import name -> the package.xml key of a Python dependency."""
OWN = {'hip_mehl_ros', 'solver'}
ROS = {
    'rclpy',
    'rcl_interfaces',
    'builtin_interfaces',
    'std_msgs',
    'geometry_msgs',
    'diagnostic_msgs',
    'sensor_msgs',
    'hip_mehl_msgs',
}


def _imports(folder: Path) -> set[str]:
    found: set[str] = set()
    for f in folder.rglob('*.py'):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.Import):
                found |= {a.name.split('.')[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                found.add(node.module.split('.')[0])
    return found - set(sys.stdlib_module_names) - {'__future__'}


def test_the_package_xml_is_format_3_and_names_every_import() -> None:
    root = ET.parse(PKG / 'package.xml').getroot()
    assert root.tag == 'package' and root.get('format') == '3'
    assert root.findtext('name') == 'hip_mehl_ros'
    assert root.findtext('export/build_type') == 'ament_python'
    for tag in ('version', 'description', 'maintainer', 'license'):
        assert (root.findtext(tag) or '').strip(), tag
    depends = {e.text for e in root.iter() if e.tag in ('depend', 'exec_depend')}
    used = _imports(ROOT / 'hip_mehl_ros') | _imports(ROOT / 'solver')
    unknown = used - OWN - ROS - set(ROSDEP)
    assert not unknown, f'imports with no package.xml key in this test: {unknown}'
    needed = {ROSDEP.get(m, m) for m in used - OWN}
    assert needed <= depends, needed - depends
    # and the launch files' own
    assert {'launch', 'launch_ros'} <= depends


def test_the_entry_points_and_launch_files() -> None:
    setup = (PKG / 'setup.py').read_text()
    for name in ('node', 'replay', 'periodic'):
        assert f"'{name} = hip_mehl_ros.ros_run:{name}'" in setup
    assert (PKG / 'resource' / 'hip_mehl_ros').is_file()
    assert '$base/lib/hip_mehl_ros' in (PKG / 'setup.cfg').read_text()
    for launch in ('node.launch.py', 'replay.launch.py'):
        py_compile.compile(str(PKG / 'launch' / launch), doraise=True)
        assert launch in setup


def test_ros_args_go_to_rclpy_and_the_rest_to_the_command(monkeypatch) -> None:
    from hip_mehl_ros import ros_run, session

    seen: list[list[str]] = []

    def fake_main(argv: list[str]) -> int:
        seen.append(argv)
        return 0

    monkeypatch.setattr(ros_run, 'main', fake_main)
    monkeypatch.setattr(session, 'ROS_ARGUMENTS', [])
    argv = ['node', '--record', 'out', '--ros-args', '-p', 'substeps:=4', '--', '--quiet']
    monkeypatch.setattr(sys, 'argv', argv)
    assert ros_run.node() == 0
    assert seen == [['node', '--record', 'out', '--quiet']]
    assert session.ROS_ARGUMENTS == ['--ros-args', '-p', 'substeps:=4']
