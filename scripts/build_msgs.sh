#!/usr/bin/env bash
# Build msg_defs/hip_mehl_msgs with rosidl and install it into the virtual environment,
# which is also the prefix of the ROS 2 Jazzy wheels (share/, lib/, site-packages).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
venv=${1:-$here/.venv}
py=$venv/bin/python
build=$here/build/hip_mehl_msgs
export AMENT_PREFIX_PATH=$venv CMAKE_PREFIX_PATH=$venv
rm -rf "$build"
mkdir -p "$(dirname "$build")"
cmake -S "$here/msg_defs/hip_mehl_msgs" -B "$build" -DCMAKE_INSTALL_PREFIX="$venv" \
  -DPython3_EXECUTABLE="$py" -DBUILD_TESTING=OFF -DCMAKE_BUILD_TYPE=Release > "$build.log" 2>&1 \
  || { tail -40 "$build.log"; exit 1; }
cmake --build "$build" -j"$(nproc)" >> "$build.log" 2>&1 || { tail -40 "$build.log"; exit 1; }
cmake --install "$build" >> "$build.log" 2>&1 || { tail -40 "$build.log"; exit 1; }
# check that rclpy can load the new types
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST "$py" -c 'import hip_mehl_msgs.msg as m; m.PressureGrid(); m.Wear(); m.State()'
echo "hip_mehl_msgs built and installed into $venv"
