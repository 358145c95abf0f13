"""The numerical core stays free of ROS."""

from __future__ import annotations

import subprocess
import sys


def test_importing_solver_imports_no_ros_module() -> None:
    code = (
        'import sys, solver, solver.gait, solver.gait.csv_import\n'
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in "
        "{'rclpy', 'rosbags', 'mcap', 'mcap_ros2', 'geometry_msgs', 'std_msgs', "
        "'rosidl_runtime_py', 'hip_mehl_ros'})\n"
        'print(bad)\n'
        'sys.exit(1 if bad else 0)\n'
    )
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stdout + out.stderr
