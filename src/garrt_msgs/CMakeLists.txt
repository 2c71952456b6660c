cmake_minimum_required(VERSION 3.8)
project(garrt_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Waypoint.msg"
  "msg/WaypointSequence.msg"
  "msg/VesselState.msg"
  "msg/VesselStateArray.msg"
  "msg/NavigableArea.msg"
  "msg/DensityGrid.msg"
  "msg/AisReport.msg"
  "srv/GetDensityGrid.srv"
  "srv/PlanPath.srv"
  "srv/ManageLifecycleNodes.srv"
  "action/ComputeEvasivePath.action"
  DEPENDENCIES std_msgs action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
