"""The node suite as launch actions: what launch/garrt.launch.py and launch/sim.launch.py start.

Each NodeLaunch becomes a launch_ros Node (a LifecycleNode for the managed ones, which the lifecycle
manager among the nodes brings up); the simulators (traffic, own ship) start once the last managed
node is active, so the simulated encounter begins with the chart and the density out.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from launch.actions import RegisterEventHandler
from launch_ros.actions import LifecycleNode, Node
from launch_ros.event_handlers import OnStateTransition

from garrt_planner.bridge.suite_setup import NodeLaunch


def node_action(node: NodeLaunch, parameter_files: Sequence[Any] = (), output: Any = "screen") -> Node:
    """The node named as its executable, with the parameter files first and its own values over them."""
    arguments = {
        "package": node.package,
        "executable": node.executable,
        "name": node.executable,
        "parameters": [*parameter_files, node.parameters],
        "output": output,
    }
    return LifecycleNode(namespace="", **arguments) if node.managed else Node(**arguments)


def suite_actions(
    nodes: Sequence[NodeLaunch],
    simulators: Sequence[NodeLaunch] = (),
    parameter_files: Sequence[Any] = (),
    output: Any = "screen",
) -> list:
    actions = [node_action(node, parameter_files, output) for node in nodes]
    if simulators:
        managed = [action for action, node in zip(actions, nodes, strict=True) if node.managed]
        actions.append(
            RegisterEventHandler(
                OnStateTransition(
                    target_lifecycle_node=managed[-1],
                    goal_state="active",
                    entities=[node_action(node, parameter_files, output) for node in simulators],
                    handle_once=True,
                )
            )
        )
    return actions
