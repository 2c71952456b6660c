"""The GARRT node suite: the chart, the density grids and the planner, each with its parameter file
from config/ (installed to share/garrt_planner/config).

    ros2 launch garrt_planner garrt.launch.py [use_sim_time:=true]
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def config(name: str) -> str:
    return os.path.join(get_package_share_directory("garrt_planner"), "config", name)


def generate_launch_description() -> LaunchDescription:
    sim_time = {"use_sim_time": LaunchConfiguration("use_sim_time")}
    return LaunchDescription(
        [
            DeclareLaunchArgument("use_sim_time", default_value="false", description="follow /clock"),
            Node(
                package="garrt_enc",
                executable="enc_map_node",
                name="enc_map_node",
                parameters=[config("enc_map_node.yaml")],
                output="screen",
            ),
            Node(
                package="garrt_planner",
                executable="density_node",
                name="density_node",
                parameters=[config("density_node.yaml")],
                output="screen",
            ),
            Node(
                package="garrt_planner",
                executable="planner_node",
                name="planner_node",
                parameters=[config("planner_node.yaml"), sim_time],
                output="screen",
            ),
        ]
    )
