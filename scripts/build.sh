#!/usr/bin/env bash
# colcon build of the workspace against the ROS 2 wheels in .venv.
set -euo pipefail
cd "$(dirname "$0")/.."
export VIRTUAL_ENV=$PWD/.venv
export PATH=$VIRTUAL_ENV/bin:$PATH
export CMAKE_PREFIX_PATH=$VIRTUAL_ENV AMENT_PREFIX_PATH=$VIRTUAL_ENV
unset COLCON_PREFIX_PATH
echo "setup: colcon build" >&2
# The wheels' CMake targets name include paths of their build machine; the project include drops them.
colcon --log-base log build --event-handlers console_cohesion- summary+ \
  --cmake-args -DBUILD_TESTING=OFF -DPython3_EXECUTABLE="$VIRTUAL_ENV/bin/python" \
  -DCMAKE_PROJECT_INCLUDE="$PWD/cmake/drop_missing_wheel_includes.cmake" \
  > log/colcon-build.out 2>&1 || { cat log/colcon-build.out >&2; exit 1; }
# Compile the planner's numba loops into their cache now, not in the first node or plan that imports them.
echo "setup: compiling the planner's loops" >&2
(set +u; source scripts/env.sh && python -c "import garrt_planner.search.curve_kernels") >&2
touch install/.garrt-built
