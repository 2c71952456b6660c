"""The simulated bridge: the node suite of garrt.launch.py on simulated time, the traffic and the own
ship, which publishes /clock at `clock_rate` x real time (config/own_ship_node.yaml).

    ros2 launch garrt_planner sim.launch.py [clock_rate:=10.0]

`garrt sim SCENARIO.yaml` runs the same suite from a scenario file without ros2 launch and writes
a report.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def config(name: str) -> str:
    return os.path.join(get_package_share_directory("garrt_planner"), "config", name)


def generate_launch_description() -> LaunchDescription:
    suite = os.path.join(get_package_share_directory("garrt_planner"), "launch", "garrt.launch.py")
    return LaunchDescription(
        [
            DeclareLaunchArgument("clock_rate", default_value="1.0", description="simulated s per wall s"),
            IncludeLaunchDescription(
                PythonLaunchDescriptionSource(suite), launch_arguments={"use_sim_time": "true"}.items()
            ),
            Node(
                package="garrt_ais_sim",
                executable="traffic_node",
                name="traffic_node",
                parameters=[config("traffic_node.yaml"), {"use_sim_time": True}],
                output="screen",
            ),
            Node(
                package="garrt_ais_sim",
                executable="own_ship_node",
                name="own_ship_node",
                parameters=[config("own_ship_node.yaml"), {"clock_rate": LaunchConfiguration("clock_rate")}],
                output="screen",
            ),
        ]
    )
