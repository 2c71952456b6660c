"""planner_node: watches the own ship and the traffic, and plans an evasive path when it must give way.

Inputs: own ship (`own_ship/state`), tracked targets (`targets`) and AIS reports (`ais/reports`,
turned into tracks by MMSI and dropped after `track_timeout_s`), the navigable area
(`navigable_area`), the density grids (`density_grid`, or the `get_density_grid` service), and the
nominal route (`nominal_route` as nav_msgs/Path, or the `nominal_route_latlon` parameter).

Every `assess_period_s` the targets are assessed (CPA/TCPA, COLREGs rules 13-15). When the own ship
must give way, a plan is made from its current position to a navigable point on the nominal route
past the encounter; it is made again when a target changes beyond its prediction, when the plan is
no longer feasible, and every `replan_period_s`. Planning runs on a worker thread with a deadline,
so subscriptions and services stay responsive. Results go out on `waypoints` (WaypointSequence:
NO_RISK with the nominal route when no deviation is needed, STAND_ON when own ship stands on),
RViz markers on `planner/markers`, health on /diagnostics. `plan_path` answers what-if requests.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor

import numpy as np
from nav_msgs.msg import Path
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from visualization_msgs.msg import MarkerArray

from garrt_enc.area_message import from_message as area_from_message
from garrt_enc.ros_parameters import declare_parameters, parameter_values
from garrt_enc.ros_runtime import run_node
from garrt_enc.ros_status import NodeStatus
from garrt_msgs.msg import AisReport, VesselState, VesselStateArray, WaypointSequence
from garrt_msgs.msg import DensityGrid as DensityGridMsg
from garrt_msgs.msg import NavigableArea as NavigableAreaMsg
from garrt_msgs.srv import GetDensityGrid, PlanPath
from garrt_planner.density.frame import in_frame
from garrt_planner.encounter.colregs import GIVE_WAY, ColregsParameters, Encounter, assess, held_encounters
from garrt_planner.encounter.kinematics import OwnShip, Vessel
from garrt_planner.encounter.target_tracks import TargetTracks
from garrt_planner.nodes.density_message import from_message as grid_from_message
from garrt_planner.nodes.plan_markers import plan_markers
from garrt_planner.nodes.plan_message import (
    own_ship_from_message,
    status_only,
    vessel_from_message,
    waypoint_sequence,
)
from garrt_planner.nodes.planner_parameters import PARAMETERS
from garrt_planner.planning.planner import (
    PlannerParameters,
    PlanningProblem,
    PlanResult,
    Status,
    plan,
)
from garrt_planner.planning.replan_policy import ReplanPolicy, remaining_path_clear
from garrt_planner.planning.route_goal import goal_on_route
from garrt_planner.search.rrt_star import SearchParameters

LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
LATCHED_GRIDS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=16,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

MAX_CLOCK_AHEAD_S = 5.0  # how far a sender's clock may run ahead of this node's before its stamps are refused


class PlannerNode(Node):
    def __init__(self) -> None:
        super().__init__("planner_node")
        declare_parameters(self, PARAMETERS)
        self._lock = threading.Lock()  # guards the state below against the worker and service threads
        self._area = None
        self._grids: dict[float, object] = {}
        self._own_msg: VesselState | None = None
        self._tracks = TargetTracks(self._value("track_timeout_s"))
        self._route_msg: np.ndarray | None = None  # (k, 2) east/north from nominal_route
        self._policy = ReplanPolicy()
        self._current: PlanResult | None = None
        self._last_situation: str | None = None
        self._job: Future | None = None
        self._job_deadline = 0.0
        self._timeout_reported = False
        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="planning")
        self._density_request = None
        self._failed_attempts = 0  # NO_PATH plans in a row for the current encounter
        self._held: dict[int, Encounter] = {}  # give-way encounters by MMSI until the target is past

        self._waypoints = self.create_publisher(WaypointSequence, "waypoints", LATCHED)
        self._markers = self.create_publisher(MarkerArray, "planner/markers", LATCHED)
        self._status = NodeStatus(self, "planner_node: evasive planning")
        self.create_subscription(VesselState, "own_ship/state", self._on_own_ship, 10)
        self.create_subscription(VesselStateArray, "targets", self._on_targets, 10)
        self.create_subscription(AisReport, "ais/reports", self._on_ais, 100)
        self.create_subscription(NavigableAreaMsg, "navigable_area", self._on_area, LATCHED)
        self.create_subscription(DensityGridMsg, "density_grid", self._on_grid, LATCHED_GRIDS)
        self.create_subscription(Path, "nominal_route", self._on_route, LATCHED)
        self._density_client = self.create_client(GetDensityGrid, "get_density_grid")
        self.create_service(
            PlanPath, "plan_path", self._on_plan_path, callback_group=MutuallyExclusiveCallbackGroup()
        )
        self.add_post_set_parameters_callback(self._on_parameters_set)
        self._assess_timer = self.create_timer(
            self._value("assess_period_s"), self._assess, callback_group=MutuallyExclusiveCallbackGroup()
        )

    # ---- parameters ----------------------------------------------------------------------------
    def _value(self, name: str):
        return parameter_values(self, [s for s in PARAMETERS if s.name == name])[name]

    def _on_parameters_set(self, params: list[Parameter]) -> None:
        with self._lock:
            self._last_situation = None  # plan again with the new settings
            self._policy.forget()
            self._tracks.timeout_s = self._value("track_timeout_s")

    def _planner_parameters(self, values: dict) -> PlannerParameters:
        search = SearchParameters(
            step_m=values["step_m"],
            time_budget_s=values["time_budget_s"],
            max_iterations=max(1, values["max_iterations"]),
            seed=values["seed"],
        )
        colregs = ColregsParameters(
            overtaking_sector_deg=values["overtaking_sector_deg"],
            head_on_bearing_deg=values["head_on_bearing_deg"],
            reciprocal_tolerance_deg=values["reciprocal_tolerance_deg"],
            dcpa_max_m=values["dcpa_max_m"],
            tcpa_max_s=values["tcpa_max_s"],
        )
        return PlannerParameters(
            domain_margin_m=values["domain_margin_m"],
            w1=values["w1"],
            w2=values["w2"],
            search=search,
            colregs=colregs,
            sampler=values["sampler"],
        )

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    # ---- inputs --------------------------------------------------------------------------------
    def _on_own_ship(self, msg: VesselState) -> None:
        fields = (msg.north, msg.east, msg.course, msg.speed)
        if not all(math.isfinite(v) for v in fields) or msg.speed < 0:
            self._status.warn("ignored an own-ship state with a NaN, infinite or negative field")
            return
        with self._lock:
            self._own_msg = msg

    def _stamp_s(self, stamp) -> float:
        """The stamp in seconds (now when unset); NaN, so the update is refused, when in the future:
        a track stamped ahead of this clock would never go stale and would hide that MMSI's real reports."""
        seconds, now = stamp.sec + stamp.nanosec * 1e-9, self._now_s()
        if seconds <= 0:
            return now
        return seconds if seconds <= now + MAX_CLOCK_AHEAD_S else math.nan

    def _on_targets(self, msg: VesselStateArray) -> None:
        time_s = self._stamp_s(msg.header.stamp)
        with self._lock:
            for state in msg.vessels:
                refused = self._tracks.update(vessel_from_message(state), time_s)
                if refused:
                    self.get_logger().warn(f"ignored target state: {refused}", throttle_duration_sec=5.0)

    def _on_ais(self, msg: AisReport) -> None:
        with self._lock:
            area = self._area
        course = msg.cog if math.isfinite(msg.cog) else msg.heading
        if area is None or not (
            math.isfinite(msg.latitude)
            and math.isfinite(msg.longitude)
            and math.isfinite(course)
            and math.isfinite(msg.sog)
        ):
            return  # without a chart there is no map frame; without course/speed no track
        if not (-90 <= msg.latitude <= 90 and -180 <= msg.longitude <= 180):
            return
        east, north = area.frame.to_local(msg.longitude, msg.latitude)
        vessel = Vessel(float(east), float(north), course, msg.sog, msg.length, int(msg.mmsi))
        with self._lock:
            refused = self._tracks.update(vessel, self._stamp_s(msg.header.stamp))
        if refused:
            self.get_logger().warn(f"ignored AIS report: {refused}", throttle_duration_sec=5.0)

    def _on_area(self, msg: NavigableAreaMsg) -> None:
        try:
            area = area_from_message(msg)
        except ValueError as error:
            self._status.error(f"ignored a malformed navigable area: {error}")
            return
        with self._lock:
            self._area = area
            self._grids = {d: in_frame(g, area.frame) for d, g in self._grids.items()}
            self._last_situation = None
            self._policy.forget()
        self.get_logger().info(
            f"navigable area for draught {area.draught_m:g} m: {area.area_m2 / 1e6:.1f} km2"
        )

    def _on_grid(self, msg: DensityGridMsg) -> None:
        try:
            grid = grid_from_message(msg)
        except ValueError as error:
            self._status.error(f"ignored a malformed density grid: {error}")
            return
        with self._lock:
            if self._area is not None:
                grid = in_frame(grid, self._area.frame)
            self._grids[grid.min_draught_m] = grid

    def _on_route(self, msg: Path) -> None:
        points = np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses], float).reshape(-1, 2)
        if len(points) < 2 or not np.isfinite(points).all():
            self._status.warn("ignored a nominal route with fewer than 2 points or NaN")
            return
        with self._lock:
            self._route_msg = points
            self._last_situation = None

    # ---- assessing and planning ----------------------------------------------------------------
    def _route(self, area) -> np.ndarray | None:
        if self._route_msg is not None:
            return self._route_msg
        latlon = np.asarray(self._value("nominal_route_latlon"), float)
        if len(latlon) < 4 or len(latlon) % 2 or not np.isfinite(latlon).all():
            return None
        east, north = area.frame.to_local(latlon[1::2], latlon[0::2])
        return np.column_stack([east, north])

    def _density_for(self, draught_m: float):
        fitting = [d for d in self._grids if d <= draught_m]
        if fitting:
            return self._grids[max(fitting)]
        if (
            self._value("use_density_service")
            and self._density_request is None
            and self._density_client.service_is_ready()
        ):
            self._density_request = self._density_client.call_async(
                GetDensityGrid.Request(min_draught=draught_m)
            )
            self._density_request.add_done_callback(self._on_density_reply)
        return None

    def _on_density_reply(self, future) -> None:
        reply = future.result()
        if reply is not None and reply.success:
            self._on_grid(reply.grid)
        self._density_request = None

    def _own_ship(self, msg: VesselState, values: dict) -> OwnShip:
        return own_ship_from_message(
            msg, values["own_length_m"], values["own_draught_m"], values["own_turning_radius_m"]
        )

    def _publish(self, message: WaypointSequence) -> None:
        message.header.stamp = self.get_clock().now().to_msg()
        self._waypoints.publish(message)

    def _assess(self) -> None:
        values = parameter_values(self, PARAMETERS)
        with self._lock:
            area, own_msg = self._area, self._own_msg
            self._tracks.drop_stale(self._now_s())
            job = self._job
        if own_msg is None:
            return
        # Plan time 0 is the time of the own ship's state: the targets are predicted to it.
        now = self._stamp_s(own_msg.header.stamp)
        with self._lock:
            targets = self._tracks.vessels_at(now)
        if area is None:
            if self._last_situation != "no_chart":
                self._last_situation = "no_chart"
                self._publish(status_only(Status.NO_CHART, "no navigable area received yet"))
                self._status.warn("waiting for the navigable area")
            return
        if job is not None and not job.done():
            if time.monotonic() > self._job_deadline and not self._timeout_reported:
                self._timeout_reported = True
                self._publish(status_only(Status.TIMEOUT, "planning did not finish before its deadline"))
                self._status.error("planning missed its deadline")
            return
        own = self._own_ship(own_msg, values)
        params = self._planner_parameters(values)
        with self._lock:
            assessments = assess(own, targets, params.colregs, self._held)
            self._held = held_encounters(assessments)
        give_way = sorted((a for a in assessments if a.encounter in GIVE_WAY), key=lambda a: a.tcpa_s)
        if give_way:
            reason = self._policy.reason(now, [a.target for a in give_way])
            if reason is None and self._current is not None and self._current.points is not None:
                if not remaining_path_clear(area, own, targets, assessments, self._current.points):
                    reason = "the current plan is no longer feasible"
            if reason is None:
                return
            # After a NO_PATH the goal moves further along the route (more room to return to it).
            past = values["goal_past_encounter_m"] * (1 + self._failed_attempts)
            ahead = own.speed * max(give_way[0].tcpa_s, 0.0) + past
            self._last_situation = "give_way"
        else:
            situation = "stand_on" if any(a.at_risk for a in assessments) else "no_risk"
            if situation == self._last_situation:
                return
            self._last_situation, reason = situation, situation.replace("_", " ")
            ahead = math.inf  # the end of the route
            self._policy.forget()
            self._failed_attempts = 0
        self._submit(area, own, targets, values, params, ahead, now, reason)

    def _goal(self, area, own: OwnShip, ahead_m: float) -> np.ndarray | None:
        route = self._route(area)
        if route is not None:
            return goal_on_route(route, own.position, ahead_m, lambda e, n: bool(area.contains(e, n)))
        if not math.isfinite(ahead_m):
            return None
        return own.position + ahead_m * np.array([math.sin(own.course), math.cos(own.course)])

    def _submit(self, area, own, targets, values, params, ahead_m, now, reason) -> None:
        goal = self._goal(area, own, ahead_m)
        if goal is None:
            self._publish(
                status_only(
                    Status.GOAL_NOT_NAVIGABLE,
                    "no navigable goal on the nominal route ahead of the own ship"
                    if self._route(area) is not None
                    else "no nominal route: set nominal_route_latlon or publish nominal_route",
                )
            )
            return
        with self._lock:
            density = self._density_for(own.draught)
        route = self._route(area)
        problem = PlanningProblem(
            area,
            own,
            (float(goal[0]), float(goal[1])),
            targets,
            density,
            nominal_route=None if route is None else route.tolist(),
            held_encounters=dict(self._held),
        )
        # Same inputs and seed give the same plan; a retry after NO_PATH draws other samples.
        search = dataclasses.replace(params.search, seed=params.search.seed + self._failed_attempts)
        params = dataclasses.replace(params, search=search)
        self._job_deadline = time.monotonic() + values["time_budget_s"] + values["deadline_margin_s"]
        self._timeout_reported = False
        self.get_logger().info(f"planning: {reason}")
        job = self._worker.submit(plan, problem, params)
        job.add_done_callback(lambda done: self._on_planned(done, targets, now, values["publish_tree"]))
        with self._lock:
            self._job = job

    def _on_planned(self, job: Future, targets: list[Vessel], planned_at: float, with_tree: bool) -> None:
        try:
            result = job.result()
        except Exception as error:  # a planner bug must not take the node down: report it
            self._publish(status_only(Status.NO_PATH, f"planning failed: {error}"))
            self._status.error(f"planning failed: {error!r}")
            return
        with self._lock:
            self._current = result
            if result.status == Status.SUCCESS:
                self._policy.planned(planned_at, targets)
            self._failed_attempts = self._failed_attempts + 1 if result.status == Status.NO_PATH else 0
        self._publish(waypoint_sequence(result))
        self._markers.publish(plan_markers(result, targets, self.get_clock().now().to_msg(), with_tree))
        report = (
            self._status.ok
            if result.status in (Status.SUCCESS, Status.NO_RISK, Status.STAND_ON)
            else self._status.warn
        )
        report(
            f"{result.status.name}: {result.message}",
            encounter=result.encounter.name,
            target_mmsi=result.target_mmsi,
            planning_time_s=f"{result.planning_time_s:.3f}",
            iterations=result.iterations,
        )

    def _on_plan_path(self, request: PlanPath.Request, response: PlanPath.Response) -> PlanPath.Response:
        values = parameter_values(self, PARAMETERS)
        with self._lock:
            area = self._area
            density = None
        if area is None:
            response.plan = status_only(Status.NO_CHART, "no navigable area received yet")
            return response
        own = self._own_ship(request.own_ship, values)
        if request.turning_radius > 0:
            own = OwnShip(
                own.east,
                own.north,
                own.course,
                own.speed,
                own.length,
                own.mmsi,
                own.draught,
                request.turning_radius,
            )
        with self._lock:
            density = self._density_for(own.draught)
        problem = PlanningProblem(
            area,
            own,
            (request.goal.east, request.goal.north),
            [vessel_from_message(t) for t in request.targets],
            density,
            plan_without_risk=True,
        )
        stamp = self.get_clock().now().to_msg()
        try:
            result = plan(problem, self._planner_parameters(values))
        except Exception as error:  # as on the worker: a bad setting or a planner bug must not end the node
            status = Status.INVALID_INPUT if isinstance(error, ValueError) else Status.NO_PATH
            response.plan = status_only(status, f"planning failed: {error}", stamp)
            self._status.error(f"plan_path failed: {error!r}")
            return response
        response.plan = waypoint_sequence(result, stamp)
        return response

    def destroy_node(self) -> None:
        self._worker.shutdown(wait=False, cancel_futures=True)
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    return run_node(PlannerNode, args=args)


if __name__ == "__main__":
    sys.exit(main())
