"""planner_node settings that the planner cannot use: refused at set time or answered with a status,
never a dead node."""

from __future__ import annotations

import pytest
from test_faults_planner import Traffic, load, start_nodes

from garrt_enc.local_frame import LocalFrame
from garrt_msgs.msg import NavigableArea, Waypoint, WaypointSequence
from garrt_msgs.srv import PlanPath
from ros_harness import plan_when_ready, set_parameters

pytestmark = pytest.mark.integration


def test_an_unknown_sampler_leaves_the_node_up_and_answering(launch, probe):
    scenario = load()
    _, planner = start_nodes(launch, scenario)
    area = probe.wait_for_message(NavigableArea, "navigable_area", timeout_s=60)
    traffic = Traffic(probe, scenario, area)
    results = set_parameters(probe, "planner_node", sampler="uniform")
    goal_east, goal_north = LocalFrame(area.origin_latitude, area.origin_longitude).to_local(
        scenario.goal[1], scenario.goal[0]
    )
    request = PlanPath.Request(own_ship=traffic.own, targets=traffic.targets,
                               goal=Waypoint(east=float(goal_east), north=float(goal_north)))  # fmt: skip
    # The setting is taken (a string parameter); the plan it cannot make is answered with the reason.
    assert results[0].successful, results[0].reason
    reply = plan_when_ready(probe, request)
    assert reply.plan.status == WaypointSequence.INVALID_INPUT and "sampler" in reply.plan.message
    assert planner.alive, planner.output()
    # Set right again, the same node plans.
    assert set_parameters(probe, "planner_node", sampler="triangulation")[0].successful
    again = plan_when_ready(probe, request).plan
    assert again.status == WaypointSequence.SUCCESS, again.message
    assert planner.alive, planner.output()
