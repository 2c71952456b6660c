"""The replanning parameters of a running planner_node (real processes), each shown by its effect:
a target that turns or leaves its prediction is replanned for only beyond the tolerance set, the
replanning period sets how often plans come, and a new assessment period is applied at once."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from test_faults_planner import load, start_nodes, state

from garrt_msgs.msg import NavigableArea, VesselState, VesselStateArray, WaypointSequence
from ros_harness import LATCHED, set_parameters

pytestmark = pytest.mark.integration
QUIET_S = 1.5  # watched for plans that must not come (6 assessments)


class MovingTraffic:
    """The own ship holding its position and one target sailing on at its course and speed (so it
    keeps to its prediction until the test turns or shifts it), both stamped now."""

    def __init__(self, probe, scenario, area: NavigableArea) -> None:
        from garrt_enc.local_frame import LocalFrame

        frame = LocalFrame(area.origin_latitude, area.origin_longitude)
        self.probe = probe
        self.own = state(scenario.own_ship, frame, 0)
        (target,) = scenario.targets
        self.target = state(target, frame, target.mmsi)
        self.since_s = self.now_s()
        self.own_pub = probe.node.create_publisher(VesselState, "own_ship/state", 10)
        self.targets_pub = probe.node.create_publisher(VesselStateArray, "targets", 10)
        self.plans = probe.collect(WaypointSequence, "waypoints", LATCHED)

    def now_s(self) -> float:
        return self.probe.node.get_clock().now().nanoseconds * 1e-9

    def _target_now(self) -> VesselState:
        t = self.now_s() - self.since_s
        target = self.target
        return VesselState(mmsi=target.mmsi, course=target.course, speed=target.speed, length=target.length,
                           east=target.east + target.speed * math.sin(target.course) * t,
                           north=target.north + target.speed * math.cos(target.course) * t)  # fmt: skip

    def change_target(self, turn_deg: float = 0.0, shift_north_m: float = 0.0) -> None:
        """From now on the target sails from where it is (shifted) on its course (turned)."""
        now = self._target_now()
        now.north += shift_north_m
        now.course = (now.course + math.radians(turn_deg)) % (2 * math.pi)
        self.target, self.since_s = now, self.now_s()

    def step(self) -> None:
        stamp = self.probe.node.get_clock().now().to_msg()
        self.own.header.stamp = stamp
        array = VesselStateArray(vessels=[self._target_now()])
        array.header.stamp = stamp
        self.own_pub.publish(self.own)
        self.targets_pub.publish(array)
        self.probe.executor.spin_once(timeout_sec=0.1)

    def plan_stamps_s(self) -> list[float]:
        return [p.header.stamp.sec + p.header.stamp.nanosec * 1e-9 for p in self.plans]

    def run(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.step()

    def next_plan(self, timeout_s: float = 20.0) -> WaypointSequence:
        count = len(self.plans)
        end = time.monotonic() + timeout_s
        while len(self.plans) == count:
            assert time.monotonic() < end, "no new plan"
            self.step()
        return self.plans[count]

    def no_plan_for(self, seconds: float) -> None:
        count = len(self.plans)
        self.run(seconds)
        assert len(self.plans) == count, [p.message for p in self.plans[count:]]


def test_replanning_parameters_take_effect_at_run_time(launch, probe):
    scenario = load()
    _, planner = start_nodes(
        launch,
        scenario,
        replan_period_s=1000.0,
        target_position_tolerance_m=1000.0,
        target_course_tolerance_deg=90.0,
        time_budget_s=0.3,
        max_iterations=3000,
    )
    area = probe.wait_for_message(NavigableArea, "navigable_area", timeout_s=60)
    traffic = MovingTraffic(probe, scenario, area)
    while traffic.next_plan(timeout_s=30.0).status != WaypointSequence.SUCCESS:
        pass  # (a NO_RISK plan comes first when the own ship is heard before the target)
    mmsi = scenario.targets[0].mmsi

    # A turn of 20 degrees: within a 90-degree tolerance nothing happens, beyond 10 degrees a new plan.
    traffic.change_target(turn_deg=20.0)
    traffic.no_plan_for(QUIET_S)
    assert set_parameters(probe, "planner_node", target_course_tolerance_deg=10.0)[0].successful
    traffic.next_plan()
    assert f"planning: target {mmsi} changed course" in planner.output()

    # 300 m off its prediction: nothing within 1000 m, a new plan beyond 100 m.
    traffic.change_target(shift_north_m=300.0)
    traffic.no_plan_for(QUIET_S)
    assert set_parameters(probe, "planner_node", target_position_tolerance_m=100.0)[0].successful
    traffic.next_plan()
    assert f"planning: target {mmsi} is 300 m from its predicted position" in planner.output()

    # A period of 1 s: plans every 1-1.75 s (the period, then the next assessment and the planning).
    assert set_parameters(probe, "planner_node", replan_period_s=1.0)[0].successful
    traffic.next_plan()
    start = len(traffic.plans)
    traffic.run(5.0)
    intervals = np.diff(traffic.plan_stamps_s()[start - 1 :])
    assert len(intervals) >= 3 and intervals.max() < 2.0, intervals
    assert "planning: replanning period of 1 s" in planner.output()

    # The assessment every 3 s instead of every 0.25 s: plans come no more often than that.
    assert set_parameters(probe, "planner_node", assess_period_s=3.0)[0].successful
    traffic.next_plan()
    start = len(traffic.plans)
    traffic.run(10.0)
    intervals = np.diff(traffic.plan_stamps_s()[start - 1 :])
    assert len(intervals) >= 2 and intervals.min() > 2.5, intervals
    assert planner.alive, planner.output()
