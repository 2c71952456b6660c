"""planner_node settings that the planner cannot use: refused at set time or answered with a status,
never a dead node."""

from __future__ import annotations

import pytest
from test_faults_planner import Traffic, load, start_nodes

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
    request = PlanPath.Request(own_ship=traffic.own, targets=traffic.targets,
                               goal=Waypoint(east=traffic.own.east + 3000.0, north=traffic.own.north))  # fmt: skip
    reply = plan_when_ready(probe, request)
    if results[0].successful:  # taken: the reply must say why no plan was made
        assert reply.plan.status == WaypointSequence.INVALID_INPUT and "sampler" in reply.plan.message
    else:
        assert "sampler" in results[0].reason
        assert reply.plan.status == WaypointSequence.SUCCESS
    assert planner.alive, planner.output()
