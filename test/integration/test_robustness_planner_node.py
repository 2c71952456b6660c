"""planner_node settings that the planner cannot use are refused when they are set, with the reason,
and leave the node planning with its settings as they were (real processes)."""

from __future__ import annotations

import math

import pytest
from test_faults_planner import Traffic, load, start_nodes

from garrt_msgs.msg import NavigableArea, WaypointSequence
from garrt_msgs.srv import PlanPath
from ros_harness import plan_when_ready, set_parameters

pytestmark = pytest.mark.integration

REFUSED = {  # value -> a part of the reason
    "sampler": ("uniform", "sampler must be one of triangulation, rejection"),
    "max_iterations": (0, "out of range"),
    "seed": (-1, "out of range"),
    "w1": (math.nan, "out of range"),
    "w2": (2, "type"),  # an integer for a double
    "time_budget_s": (120.0, "out of range"),
    "density_share": (1.5, "out of range"),
    "nominal_route_latlon": ([55.5, 10.5, 55.6], "2 points or more"),
    "nominal_route_durability": ("volatile", "read-only"),
    "frame_id": ("odom", "read-only"),
}


def test_unusable_settings_are_refused_with_the_reason_and_planning_goes_on(launch, probe):
    scenario = load()
    _, planner = start_nodes(launch, scenario)
    area = probe.wait_for_message(NavigableArea, "navigable_area", timeout_s=60)
    traffic = Traffic(probe, scenario, area)
    traffic.until(lambda p: p.status == WaypointSequence.SUCCESS)

    results = set_parameters(probe, "planner_node", **{name: value for name, (value, _) in REFUSED.items()})
    for (name, (_, reason)), result in zip(REFUSED.items(), results, strict=True):
        assert not result.successful and reason in result.reason, (name, result.reason)
    assert set_parameters(probe, "planner_node", sampler="rejection")[0].successful  # a valid one is taken

    request = PlanPath.Request(own_ship=traffic.own, targets=traffic.targets,
                               goal=traffic.plans[-1].waypoints[-1])  # fmt: skip
    reply = plan_when_ready(probe, request)
    assert reply.plan.status == WaypointSequence.SUCCESS, reply.plan.message
    after = traffic.now_ns()
    again = traffic.until(lambda p: p.status == WaypointSequence.SUCCESS, after_ns=after)
    assert again.encounter == WaypointSequence.HEAD_ON  # replanned with the sampler now set
    assert planner.alive, planner.output()
