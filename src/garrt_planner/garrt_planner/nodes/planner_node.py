"""planner_node: watches the own ship and the traffic, and plans an evasive path when it must give way.

A managed (lifecycle) node, brought up by the suite's lifecycle_manager (or `ros2 lifecycle set`).
configure: read and check every parameter (a bad one fails the transition with the reason on
/diagnostics; one rclpy refuses, of the wrong type or out of range, ends the process at start-up
with exit code 2 and the reason), make the publishers and the planning worker; activate: subscribe,
serve and assess; deactivate: stop subscribing, serving and assessing (a plan still running is
dropped); cleanup: free the worker, the chart, the grids and the tracks.

Inputs: own ship (`own_ship/state`), tracked targets (`targets`) and AIS reports (`ais/reports`, best
effort like any sensor data, turned into tracks by MMSI and dropped after `track_timeout_s`), the
navigable area (`navigable_area`, and `navigable_area/charted`, the chart by its charted depths alone:
planned in only to bring the own ship out of water the area's rule calls too shallow), the density grids (`density_grid`, or the `get_density_grid`
service), the nominal route (`nominal_route` as nav_msgs/Path with `nominal_route_durability`, or
the `nominal_route_latlon` parameter).

The decisions (when and towards what to plan, the seed, the density class, late results) are the
ROS-free `Supervisor`'s; this node translates messages for it (planner_subscriptions.py), runs its
plans on a worker thread with a deadline and publishes: `waypoints` (WaypointSequence), `plan` (nav_msgs/Path, the same
waypoints' track, its turns as sailed), `planner/markers`, /diagnostics. What-if planning: the `compute_evasive_path` action
(feedback and cancel) and the `plan_path` service (what_if.py).

Threads: subscriptions, the assessment timer, the worker's results and the what-if requests run on
different threads; every field they share is read and written under `_lock`.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import sys
import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor

import numpy as np
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray

from garrt_enc.area.navigable_area import NavigableArea
from garrt_enc.ros.parameters import check_values, declare_parameters, parameter_values
from garrt_enc.ros.runtime import run_node
from garrt_enc.ros.status import NodeStatus
from garrt_msgs.msg import VesselState
from garrt_msgs.srv import GetDensityGrid
from garrt_planner.encounter.kinematics import OwnShip
from garrt_planner.encounter.target_tracks import TargetTracks
from garrt_planner.nodes.clock_rate import ClockRate
from garrt_planner.nodes.plan_message import own_ship_from_message
from garrt_planner.nodes.plan_outputs import PlanOutputs
from garrt_planner.nodes.planner_inputs import route_of_latlon
from garrt_planner.nodes.planner_parameters import PARAMETERS, planner_parameters, supervisor_parameters
from garrt_planner.nodes.planner_subscriptions import PlannerSubscriptions
from garrt_planner.nodes.vessel_markers import vessel_markers
from garrt_planner.nodes.what_if import WhatIfServer
from garrt_planner.planning.planner import plan
from garrt_planner.planning.problem import PlanResult, Status
from garrt_planner.planning.supervisor import Picture, PlanJob, Report, Supervisor

VESSEL_MARKER_ASSESSMENTS = 3  # a vessel marker lives this many assessment periods
PLANNED_STATUSES = (Status.SUCCESS, Status.NO_RISK, Status.STAND_ON)
# Changing these re-plans the situation (the planner's own settings re-plan by themselves).
REPLANNING_PARAMETERS = {
    "own_length_m",
    "own_draught_m",
    "own_turning_radius_m",
    "nominal_route_latlon",
    "goal_past_encounter_m",
}
SUCCESS, FAILURE = TransitionCallbackReturn.SUCCESS, TransitionCallbackReturn.FAILURE


def _logged(transition):
    """A lifecycle transition whose exception is reported (rclpy turns it into ERROR silently)."""

    @functools.wraps(transition)
    def run(self: PlannerNode, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            return transition(self, state)
        except Exception as error:
            self._status.error(f"{transition.__name__} failed: {error!r}")
            raise

    return run


class PlannerNode(PlannerSubscriptions, LifecycleNode):
    def __init__(self) -> None:
        super().__init__("planner_node")
        declare_parameters(self, PARAMETERS)
        self._status = NodeStatus(self, "planner_node: evasive planning")
        self._lock = threading.Lock()  # guards the state below against the callbacks' threads
        self._values: dict = parameter_values(self, PARAMETERS)
        self._supervisor: Supervisor | None = None  # configured
        self._tracks: TargetTracks | None = None
        self._encounters: dict[int, str] = {}  # MMSI -> encounter of the last plan, for the vessel labels
        self._own_msg: VesselState | None = None
        self._area: NavigableArea | None = None
        self._area_stamp: tuple[int, int] | None = None  # the area's header stamp
        # navigable_area/charted, the fallback water, and its stamp: it goes with the area of that stamp
        self._charted: tuple[NavigableArea, tuple[int, int]] | None = None
        self._grids: dict[float, object] = {}
        self._route_msg: np.ndarray | None = None  # (k, 2) east/north from nominal_route
        self._clock_rate = ClockRate()  # this node's clock against the wall, sampled at each assessment
        self._density_request = None
        self._worker: ThreadPoolExecutor | None = None
        self._outputs: PlanOutputs | None = None  # configured
        self._what_if = WhatIfServer(self, self._what_if_inputs, self._own_ship, self._status)
        # while active: the subscriptions, the density client, the what-if service and action server
        self._subscriptions_held: list = []
        self._density_client = None  # under the lock (the assessment asks it)
        self._assess_group = MutuallyExclusiveCallbackGroup()
        self._assess_timer = None
        self.add_post_set_parameters_callback(self._on_parameters_set)
        self._status.warn("unconfigured")

    # ---- lifecycle -----------------------------------------------------------------------------
    @_logged
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        values = parameter_values(self, PARAMETERS)
        reason = check_values(values, PARAMETERS)  # what rclpy did not check at start-up
        if reason:
            self._status.error(f"configure failed: {reason}")
            return FAILURE
        with self._lock:
            self._values = values
            self._supervisor = Supervisor(planner_parameters(values), supervisor_parameters(values))
            self._tracks = TargetTracks(values["track_timeout_s"])
        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="planning")
        self._outputs = PlanOutputs(self)
        self._status.ok("configured (inactive)")
        return super().on_configure(state)

    @_logged
    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        result = super().on_activate(state)  # the publishers first: the timer may publish at once
        values = self._values
        self._subscriptions_held = self._subscribe(values["nominal_route_durability"])
        client = self.create_client(GetDensityGrid, "get_density_grid")
        with self._lock:
            self._density_client = client
        self._what_if.serve()
        self._start_timer(values["assess_period_s"])
        self._status.ok("active")
        return result

    @_logged
    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._stop_serving()
        self._status.ok("deactivated (inactive)")
        return super().on_deactivate(state)

    @_logged
    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._free()
        self._status.warn("unconfigured")
        return super().on_cleanup(state)

    @_logged
    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._stop_serving()
        self._free()
        return super().on_shutdown(state)

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._stop_serving()
        self._free()
        self._status.error("an error in a transition: back to unconfigured")
        return SUCCESS

    def _stop_serving(self) -> None:
        """Undo activate: no timer, subscriptions, client, service or action server; the running plan
        is dropped. Waits for a running what-if, which the stop request ends early."""
        if self._assess_timer is not None:
            self.destroy_timer(self._assess_timer)
            self._assess_timer = None
        for subscription in self._subscriptions_held:
            self.destroy_subscription(subscription)
        self._subscriptions_held = []
        self._what_if.stop()
        with self._lock:
            if self._supervisor is not None:
                self._supervisor.abandon()
            client, self._density_client, self._density_request = self._density_client, None, None
        if client is not None:
            self.destroy_client(client)

    def _free(self) -> None:
        """Undo configure: the publishers, the worker and everything received."""
        if self._outputs is not None:
            self._outputs.destroy()
            self._outputs = None
        if self._worker is not None:
            self._worker.shutdown(wait=False, cancel_futures=True)
            self._worker = None
        with self._lock:
            self._supervisor = self._tracks = self._own_msg = self._area = self._charted = None
            self._route_msg = None
            self._grids = {}
        self._what_if.free()

    def _start_timer(self, period_s: float) -> None:
        if self._assess_timer is not None:
            self.destroy_timer(self._assess_timer)
        self._assess_timer = self.create_timer(period_s, self._assess, callback_group=self._assess_group)

    def destroy_node(self) -> None:
        if self._worker is not None:
            self._worker.shutdown(wait=False, cancel_futures=True)
        super().destroy_node()

    # ---- parameters ----------------------------------------------------------------------------
    def _on_parameters_set(self, params: list[Parameter]) -> None:
        names = {p.name for p in params}
        values = parameter_values(self, PARAMETERS)
        with self._lock:
            self._values = values
            if self._supervisor is None:
                return  # applied at configure
            self._supervisor.configure(planner_parameters(values), supervisor_parameters(values))
            self._tracks.timeout_s = values["track_timeout_s"]
            if names & REPLANNING_PARAMETERS:
                self._supervisor.replan_now()
        if "assess_period_s" in names and self._assess_timer is not None:
            self._start_timer(values["assess_period_s"])

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    # ---- assessing and planning ----------------------------------------------------------------
    def _picture(self) -> Picture:
        """What the supervisor assesses: the own ship, the targets predicted to the time of its
        state (plan time 0), the chart, the route and the grids. Called under the lock."""
        values, own_msg = self._values, self._own_msg
        if own_msg is None:
            return Picture(None, math.nan)
        time_s, now_s = self._stamp_s(own_msg.header.stamp), self._now_s()
        own = self._own_ship(own_msg, values["own_turning_radius_m"])
        targets = self._tracks.vessels_at(time_s)
        rate = self._clock_rate.update(now_s, time.monotonic())
        return Picture(own, time_s, targets, self._area, self._route(), dict(self._grids),
                       state_age_s=now_s - time_s, clock_rate=rate, charted_area=self._charted_area())  # fmt: skip

    def _charted_area(self) -> NavigableArea | None:
        """The fallback water published with the current area (none while the two do not match)."""
        if self._charted is None or self._charted[1] != self._area_stamp:
            return None
        return self._charted[0]

    def _vessel_markers(self, picture: Picture) -> MarkerArray:
        """The vessels now, each marker living a few assessments. Called under the lock."""
        targets = picture.targets if picture.own is not None else self._tracks.vessels_at(self._now_s())
        header = Header(stamp=self.get_clock().now().to_msg(), frame_id=self._values["frame_id"])
        lifetime_s = VESSEL_MARKER_ASSESSMENTS * self._values["assess_period_s"]
        return vessel_markers(picture.own, targets, self._encounters, header, lifetime_s)

    def _own_ship(self, msg: VesselState, turning_radius_m: float) -> OwnShip:
        values = self._values
        return own_ship_from_message(msg, values["own_length_m"], values["own_draught_m"], turning_radius_m,
                                     values["own_beam_m"], values["own_yaw_time_constant_s"])  # fmt: skip

    def _what_if_inputs(self) -> tuple[NavigableArea | None, dict, dict]:
        """What a what-if plans with: the area, the density grids and the parameters, as they are now."""
        with self._lock:
            return self._area, dict(self._grids), self._values

    def _route(self) -> np.ndarray | None:
        if self._route_msg is not None:
            return self._route_msg
        if self._area is None:
            return None
        return route_of_latlon(self._values["nominal_route_latlon"], self._area.frame)  # checked when set

    def _assess(self) -> None:
        with self._lock:
            if self._supervisor is None:
                return
            self._tracks.drop_stale(self._now_s())
            picture = self._picture()
            action = self._supervisor.step(picture, time.monotonic())
            vessels = self._vessel_markers(picture)
        if self._outputs is not None:
            self._outputs.vessels(vessels)
        if isinstance(action, Report):
            self._publish_report(action)
        elif isinstance(action, PlanJob):
            self._submit(action)

    def _submit(self, job: PlanJob) -> None:
        self.get_logger().info(f"planning: {job.reason}")
        if job.experience is None:
            self._request_density(job.problem.own_ship.draught)
        try:
            future = self._worker.submit(plan, job.problem, job.params)
        except (RuntimeError, AttributeError):  # the worker was shut down meanwhile (cleanup)
            return
        future.add_done_callback(functools.partial(self._on_planned, job))

    def _on_planned(self, job: PlanJob, future: Future) -> None:
        try:
            result = future.result()
        except Exception as error:  # a planner bug must not take the node down: report it
            self._status.error(f"planning failed: {error!r}")
            result = PlanResult(Status.NO_PATH, f"planning failed: {error}")
        with self._lock:
            supervisor, values = self._supervisor, self._values
            published = None if supervisor is None else supervisor.finished(job.job_id, result)
            if published is not None and published.target_mmsi:
                self._encounters = {int(published.target_mmsi): published.encounter.name}
            if published is not None:
                counters = {**dataclasses.asdict(supervisor.counters), **self._tracks.diagnostics()}
        if published is None:
            self.get_logger().warn(
                f"dropped the result of plan {job.job_id} ({result.status.name}): it came after its "
                "deadline or the node stopped planning"
            )
            return
        outputs = self._outputs
        if outputs is not None:  # nothing once cleaned up
            outputs.plan(published, job.problem.targets, values["frame_id"], values["publish_tree"])
        self._report_plan(published, job, counters)

    def _report_plan(self, result: PlanResult, job: PlanJob, counters: dict) -> None:
        experience = job.experience
        density = "none received" if experience is None else experience.describe()
        fine = result.status in PLANNED_STATUSES and not result.charted_depths_only
        fine = fine and (experience is None or experience.deep_enough)
        report = self._status.ok if fine else self._status.warn
        report(
            f"{result.status.name}: {result.message}",
            encounter=result.encounter.name,
            target_mmsi=result.target_mmsi,
            planning_time_s=f"{result.planning_time_s:.3f}",
            iterations=result.iterations,
            density=density,
            density_deep_enough=experience is not None and experience.deep_enough,
            charted_depths_only=result.charted_depths_only,
            **counters,
        )

    def _publish_report(self, report: Report) -> None:
        with self._lock:
            frame_id = self._values["frame_id"]
        outputs = self._outputs
        if outputs is not None:
            outputs.status(report.status, report.message, frame_id)
        (self._status.error if report.status == Status.TIMEOUT else self._status.warn)(report.message)


def main(args: list[str] | None = None) -> int:
    # Subscriptions, the assessment, a what-if and a cancel of it each need a thread at times.
    return run_node(PlannerNode, args=args, threads=4)


if __name__ == "__main__":
    sys.exit(main())
