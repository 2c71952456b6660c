"""The GARRT node suite: enc_map_node, density_node and planner_node with the lifecycle manager that
brings the managed ones up, parameters from config/garrt.yaml (installed to share/garrt_planner/config).

    ros2 launch garrt_planner garrt.launch.py [params_file:=my.yaml] [draught_m:=8.0] [use_sim_time:=true]

`draught_m` is the own ship's draught for the chart (enc_map_node draught_m) and the planner
(planner_node own_draught_m) alike.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.parameter_descriptions import ParameterValue

from garrt_enc.navigable_area import DEFAULT_DRAUGHT_M
from garrt_planner.bridge.launch_actions import suite_actions
from garrt_planner.bridge.suite_setup import NodeLaunch, lifecycle_manager


def generate_launch_description() -> LaunchDescription:
    config = os.path.join(get_package_share_directory("garrt_planner"), "config", "garrt.yaml")
    draught = ParameterValue(LaunchConfiguration("draught_m"), value_type=float)
    sim_time = ParameterValue(LaunchConfiguration("use_sim_time"), value_type=bool)
    nodes = [
        NodeLaunch("garrt_enc", "enc_map_node", {"draught_m": draught}),
        NodeLaunch("garrt_planner", "density_node", {}),
        NodeLaunch("garrt_planner", "planner_node", {"own_draught_m": draught, "use_sim_time": sim_time}),
    ]
    nodes.append(lifecycle_manager(nodes))
    return LaunchDescription(
        [
            DeclareLaunchArgument("params_file", default_value=config, description="the suite's parameters"),
            DeclareLaunchArgument(
                "draught_m", default_value=str(DEFAULT_DRAUGHT_M), description="own ship's draught, m"
            ),
            DeclareLaunchArgument("use_sim_time", default_value="false", description="follow /clock"),
            *suite_actions(nodes, parameter_files=[LaunchConfiguration("params_file")]),
        ]
    )
