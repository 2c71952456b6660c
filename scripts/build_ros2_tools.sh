#!/usr/bin/env bash
# colcon build of the vendored ROS 2 Jazzy tools (the ros2 command line, launch, launch_ros,
# launch_testing, ...) as an underlay in .venv/ros2-jazzy, against the ROS 2 wheels in .venv.
# The sources stay where they are (read only); nothing of them enters the repository.
# Called by make when the sources or this script changed. On a ROS 2 Jazzy install these tools come
# with ros-jazzy-ros-base and nothing here is used.
set -euo pipefail
cd "$(dirname "$0")/.."
source=${1:?usage: build_ros2_tools.sh VENDOR_DIR}
export VIRTUAL_ENV=$PWD/.venv
export PATH=$VIRTUAL_ENV/bin:$PATH
export CMAKE_PREFIX_PATH=$VIRTUAL_ENV AMENT_PREFIX_PATH=$VIRTUAL_ENV
unset COLCON_PREFIX_PATH
underlay=$VIRTUAL_ENV/ros2-jazzy
mkdir -p log
echo "setup: colcon build of the ROS 2 tools in $source (first time: about a minute)" >&2
rm -rf "$underlay"
# The same CMake arguments as the workspace build (scripts/build.sh): composition_interfaces is an
# interface package built against the wheels.
colcon --log-base log/ros2-jazzy build --base-paths "$source" \
  --build-base "$underlay/build" --install-base "$underlay/install" \
  --event-handlers console_cohesion- summary+ \
  --cmake-args -DBUILD_TESTING=OFF -DPython3_EXECUTABLE="$VIRTUAL_ENV/bin/python" \
  -DCMAKE_PROJECT_INCLUDE="$PWD/cmake/drop_missing_wheel_includes.cmake" \
  > log/colcon-build-ros2-jazzy.out 2>&1 || { cat log/colcon-build-ros2-jazzy.out >&2; exit 1; }
touch "$underlay/.garrt-built"
