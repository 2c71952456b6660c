"""Faults around a running planner_node (real processes): the map node restarted, no density grid,
targets that stop reporting or report from the future."""

from __future__ import annotations

import math
import time
from pathlib import Path

import pytest

from garrt_msgs.msg import NavigableArea, VesselState, VesselStateArray, Waypoint, WaypointSequence
from garrt_msgs.srv import PlanPath
from ros_harness import LATCHED, plan_when_ready, set_parameters

pytestmark = pytest.mark.integration
CONFIG = Path(__file__).resolve().parents[2] / "config"
PLAN_DEADLINE_S = 30.0
NO_DENSITY = "no density: w1 has no effect"


def load(name: str = "synthetic_head_on"):
    from garrt_planner.planning.scenario import load_scenario

    return load_scenario(CONFIG / f"{name}.yaml")


def state(vessel, frame, mmsi: int) -> VesselState:
    east, north, course, speed = vessel.in_frame(frame)
    return VesselState(
        mmsi=mmsi, north=float(north), east=float(east), course=float(course), speed=float(speed),
        heading=float(course), length=float(vessel.length_m), beam=math.nan,
        draught=float(vessel.draught_m) if vessel.draught_m else math.nan,
    )  # fmt: skip


def start_nodes(launch, scenario, activate: bool = True, **planner_overrides):
    """enc_map_node and planner_node for a scenario, both brought up (the planner only with
    `activate`); returns (map process, planner process)."""
    from garrt_planner.bridge.suite_setup import enc_map_parameters, planner_parameters

    chart = launch("garrt_enc", "enc_map_node", parameters=enc_map_parameters(scenario))
    parameters = {**planner_parameters(scenario), "assess_period_s": 0.25, **planner_overrides}
    return chart, launch("garrt_planner", "planner_node", activate=activate, parameters=parameters)


class Traffic:
    """Publishes the own ship (and the scenario's targets while `with_targets`) as a tracker would."""

    def __init__(self, probe, scenario, area: NavigableArea) -> None:
        from garrt_enc.local_frame import LocalFrame

        self.probe, self.with_targets = probe, True
        frame = LocalFrame(area.origin_latitude, area.origin_longitude)
        self.own = state(scenario.own_ship, frame, 0)
        self.targets = [state(t, frame, t.mmsi) for t in scenario.targets]
        self.own_pub = probe.node.create_publisher(VesselState, "own_ship/state", 10)
        self.targets_pub = probe.node.create_publisher(VesselStateArray, "targets", 10)
        self.plans = probe.collect(WaypointSequence, "waypoints", LATCHED)

    def now_ns(self) -> int:
        return self.probe.node.get_clock().now().nanoseconds

    def step(self) -> None:
        self.own_pub.publish(self.own)
        if self.with_targets:
            array = VesselStateArray(vessels=self.targets)
            array.header.stamp = self.probe.node.get_clock().now().to_msg()
            self.targets_pub.publish(array)
        self.probe.executor.spin_once(timeout_sec=0.2)

    def until(self, accept, after_ns: int = 0, timeout_s: float = PLAN_DEADLINE_S) -> WaypointSequence:
        """Publish until a plan stamped after `after_ns` that `accept`s arrives."""

        def fresh(p) -> bool:
            return p.header.stamp.sec * 10**9 + p.header.stamp.nanosec > after_ns and accept(p)

        def arrived() -> bool:
            self.step()
            return any(fresh(p) for p in self.plans)

        self.probe.spin_until(arrived, timeout_s, "an accepted plan on /waypoints")
        return next(p for p in self.plans if fresh(p))


def success(plan: WaypointSequence) -> bool:
    return plan.status == WaypointSequence.SUCCESS


def test_map_node_restart_keeps_the_last_area_and_planning_resumes(launch, probe):
    scenario = load()
    chart, planner = start_nodes(launch, scenario)
    area = probe.wait_for_message(NavigableArea, "navigable_area", timeout_s=60)
    traffic = Traffic(probe, scenario, area)
    traffic.until(success)

    assert chart.stop() == 0
    stopped = traffic.now_ns()
    assert set_parameters(probe, "planner_node", seed=2)[0].successful  # forces a new plan
    during = traffic.until(success, after_ns=stopped)
    assert during.encounter == WaypointSequence.HEAD_ON and during.waypoints

    from garrt_planner.bridge.suite_setup import enc_map_parameters

    restarted_at = traffic.now_ns()
    launch("garrt_enc", "enc_map_node", parameters=enc_map_parameters(scenario))
    again = probe.wait_for_message(
        NavigableArea, "navigable_area", timeout_s=60,
        accept=lambda m: m.header.stamp.sec * 10**9 + m.header.stamp.nanosec > restarted_at,
    )  # fmt: skip
    assert again.area == pytest.approx(area.area)
    after = traffic.until(success, after_ns=restarted_at)  # the new area resets and replans
    assert after.encounter == WaypointSequence.HEAD_ON
    assert planner.alive, planner.output()
    assert planner.output().count("navigable area for draught") >= 2  # the first area, then the new one


def test_without_a_density_grid_the_plan_says_w1_has_no_effect(launch, probe):
    scenario = load()
    _, planner = start_nodes(launch, scenario, w1=5.0)  # no density_node runs
    area = probe.wait_for_message(NavigableArea, "navigable_area", timeout_s=60)
    traffic = Traffic(probe, scenario, area)
    published = traffic.until(success)
    assert NO_DENSITY in published.message and "cost = w2 * length" in published.message
    assert published.cost == pytest.approx(published.length, rel=1e-6)  # w2 = 1: cost is the length

    request = PlanPath.Request(own_ship=traffic.own, targets=traffic.targets)
    from garrt_enc.local_frame import LocalFrame

    goal_east, goal_north = LocalFrame(area.origin_latitude, area.origin_longitude).to_local(
        scenario.goal[1], scenario.goal[0]
    )
    request.goal = Waypoint(north=float(goal_north), east=float(goal_east))
    reply = plan_when_ready(probe, request)
    assert reply.plan.status == WaypointSequence.SUCCESS and NO_DENSITY in reply.plan.message
    assert planner.alive, planner.output()


def test_stale_targets_stop_causing_plans_after_their_timeout(launch, probe):
    scenario = load()
    timeout_s = 2.0
    _, planner = start_nodes(launch, scenario, track_timeout_s=timeout_s)
    area = probe.wait_for_message(NavigableArea, "navigable_area", timeout_s=60)
    traffic = Traffic(probe, scenario, area)
    traffic.until(success)
    traffic.with_targets = False  # the target stops reporting; the own ship goes on
    silent_at, started = traffic.now_ns(), time.monotonic()
    no_risk = traffic.until(lambda p: p.status == WaypointSequence.NO_RISK, after_ns=silent_at)
    waited = time.monotonic() - started
    assert timeout_s - 0.5 <= waited <= timeout_s + 10.0, waited
    assert no_risk.encounter == WaypointSequence.NONE and len(no_risk.waypoints) >= 2
    assert planner.alive, planner.output()


def test_a_report_from_the_future_does_not_hide_the_real_target(launch, probe):
    scenario = load()
    _, planner = start_nodes(launch, scenario)
    area = probe.wait_for_message(NavigableArea, "navigable_area", timeout_s=60)
    traffic = Traffic(probe, scenario, area)
    elsewhere = [  # the same MMSIs an hour ahead, 50 km away: no risk if they were believed
        VesselState(mmsi=t.mmsi, north=t.north + 50_000.0, east=t.east, course=t.course, speed=t.speed,
                    heading=t.course, length=t.length)
        for t in traffic.targets
    ]  # fmt: skip
    future = VesselStateArray(vessels=elsewhere)
    future.header.stamp.sec = probe.node.get_clock().now().seconds_nanoseconds()[0] + 3600
    probe.wait_for_subscribers(traffic.targets_pub)
    for _ in range(10):  # an hour ahead: refused, so the real reports that follow are used
        traffic.targets_pub.publish(future)
        probe.executor.spin_once(timeout_sec=0.05)
    plan = traffic.until(success)
    assert plan.encounter == WaypointSequence.HEAD_ON and plan.target_mmsi == scenario.targets[0].mmsi
    assert planner.alive, planner.output()
