# Source this file to use the built workspace: the venv with the ROS 2 wheels plus install/.
# (On a normal ROS 2 Jazzy install, source /opt/ros/jazzy/setup.bash and install/setup.bash instead.)
_garrt_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export VIRTUAL_ENV=$_garrt_root/.venv
export PATH=$VIRTUAL_ENV/bin:$PATH
export AMENT_PREFIX_PATH=$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}
export RMW_IMPLEMENTATION=${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
export ROS_LOG_DIR=${ROS_LOG_DIR:-$_garrt_root/log/ros}
# The ROS 2 tools (ros2, launch) built by `make setup` from the vendored sources, when they are there.
if [ -f "$_garrt_root/.venv/ros2-jazzy/install/local_setup.bash" ]; then
  # shellcheck disable=SC1091
  source "$_garrt_root/.venv/ros2-jazzy/install/local_setup.bash"
fi
# shellcheck disable=SC1091
source "$_garrt_root/install/local_setup.bash"
unset _garrt_root
