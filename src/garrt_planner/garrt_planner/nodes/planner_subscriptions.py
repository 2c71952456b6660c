"""What planner_node hears: its subscriptions and the callbacks that check each message, translate
it (planner_inputs) and keep it for the next assessment under the node's lock; and the density
grid asked of density_node's service when none has been received.

PlannerSubscriptions is a part of PlannerNode: it works on the node's state (planner_node.py).
"""

from __future__ import annotations

import math

from nav_msgs.msg import Path
from rclpy.qos import QoSProfile, ReliabilityPolicy

from garrt_enc.area.navigable_area import NavigableArea
from garrt_enc.nodes.area_message import from_message as area_from_message
from garrt_enc.ros.qos import LATCHED, LATCHED_GRIDS
from garrt_msgs.msg import AisReport, VesselState, VesselStateArray
from garrt_msgs.msg import DensityGrid as DensityGridMsg
from garrt_msgs.msg import NavigableArea as NavigableAreaMsg
from garrt_msgs.srv import GetDensityGrid
from garrt_planner.density.frame import in_frame
from garrt_planner.nodes.density_message import from_message as grid_from_message
from garrt_planner.nodes.plan_message import vessel_from_message
from garrt_planner.nodes.planner_inputs import (
    AIS_REPORTS,
    OWN_SHIP_STATE,
    ROUTE_DURABILITY,
    route_of_path,
    stamp_seconds,
    vessel_from_ais,
)


class PlannerSubscriptions:
    def _subscribe(self, route_durability: str) -> list:
        """The subscriptions of an active node."""
        route_qos = QoSProfile(
            depth=1,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=ROUTE_DURABILITY[route_durability],
        )
        return [
            self.create_subscription(VesselState, "own_ship/state", self._on_own_ship, OWN_SHIP_STATE),
            self.create_subscription(VesselStateArray, "targets", self._on_targets, 10),
            self.create_subscription(AisReport, "ais/reports", self._on_ais, AIS_REPORTS),
            self.create_subscription(NavigableAreaMsg, "navigable_area", self._on_area, LATCHED),
            self.create_subscription(
                NavigableAreaMsg, "navigable_area/charted", self._on_charted_area, LATCHED
            ),
            self.create_subscription(DensityGridMsg, "density_grid", self._on_grid, LATCHED_GRIDS),
            self.create_subscription(Path, "nominal_route", self._on_route, route_qos),
        ]

    def _stamp_s(self, stamp) -> float:
        return stamp_seconds(stamp, self._now_s())

    def _on_own_ship(self, msg: VesselState) -> None:
        fields = (msg.north, msg.east, msg.course, msg.speed)
        if not all(math.isfinite(v) for v in fields) or msg.speed < 0:
            self._status.warn("ignored an own-ship state with a NaN, infinite or negative field")
            return
        if math.isnan(self._stamp_s(msg.header.stamp)):
            self._status.warn("ignored an own-ship state stamped in the future")
            return
        with self._lock:
            self._own_msg = msg

    def _on_targets(self, msg: VesselStateArray) -> None:
        time_s = self._stamp_s(msg.header.stamp)
        with self._lock:
            if self._tracks is None:
                return
            refusals = [self._tracks.update(vessel_from_message(state), time_s) for state in msg.vessels]
        for refused in filter(None, refusals):
            self.get_logger().warn(f"ignored target state: {refused}", throttle_duration_sec=5.0)

    def _on_ais(self, msg: AisReport) -> None:
        time_s = self._stamp_s(msg.header.stamp)
        with self._lock:
            if self._area is None or self._tracks is None or self._supervisor is None:
                return  # without a chart there is no map frame
            vessel = vessel_from_ais(msg, self._area.frame, self._supervisor.planner.colregs)
            refused = None if vessel is None else self._tracks.update(vessel, time_s)
        if refused:
            self.get_logger().warn(f"ignored AIS report: {refused}", throttle_duration_sec=5.0)

    def _area_from(self, msg: NavigableAreaMsg, what: str) -> NavigableArea | None:
        try:
            return area_from_message(msg)
        except ValueError as error:
            self._status.error(f"ignored a malformed {what}: {error}")
            return None

    def _on_charted_area(self, msg: NavigableAreaMsg) -> None:
        """The fallback water: planned in only to bring the own ship out of water the navigable area's
        rule calls too shallow (planner.PlanningProblem.charted_area)."""
        area = self._area_from(msg, "charted-only area")
        if area is not None:
            with self._lock:
                self._charted = (area, _stamp_key(msg.header.stamp))

    def _on_area(self, msg: NavigableAreaMsg) -> None:
        area = self._area_from(msg, "navigable area")
        if area is None:
            return
        with self._lock:
            self._area, self._area_stamp = area, _stamp_key(msg.header.stamp)
            self._grids = self._grids_in_frame(area)
            if self._supervisor is not None:
                self._supervisor.replan_now()
        self.get_logger().info(
            f"navigable area for draught {area.draught_m:g} m: {area.area_m2 / 1e6:.1f} km2"
        )

    def _grids_in_frame(self, area) -> dict:
        """The grids received so far, re-projected into a new chart's frame; those it cannot hold dropped."""
        grids = {}
        for draught, grid in self._grids.items():
            try:
                grids[draught] = in_frame(grid, area.frame)
            except ValueError as error:
                self._status.error(f"dropped the density grid of class {draught:g} m: {error}")
        return grids

    def _on_grid(self, msg: DensityGridMsg) -> None:
        try:
            grid = grid_from_message(msg)
        except ValueError as error:
            self._status.error(f"ignored a malformed density grid: {error}")
            return
        with self._lock:
            if self._area is not None:
                try:
                    grid = in_frame(grid, self._area.frame)
                except ValueError as error:  # a grid the chart's frame cannot hold
                    self._status.error(f"ignored a density grid: {error}")
                    return
            self._grids[grid.min_draught_m] = grid

    def _on_route(self, msg: Path) -> None:
        points = route_of_path(msg)
        if points is None:
            self._status.warn("ignored a nominal route with fewer than 2 points or NaN")
            return
        with self._lock:
            self._route_msg = points
            if self._supervisor is not None:
                self._supervisor.replan_now()

    def _request_density(self, draught_m: float) -> None:
        """Ask density_node for a grid (once at a time) when none has been received."""
        with self._lock:
            client = self._density_client
            if (
                not self._values["use_density_service"]
                or self._density_request is not None
                or client is None
                or not client.service_is_ready()
            ):
                return
            request = self._density_request = client.call_async(GetDensityGrid.Request(min_draught=draught_m))
        request.add_done_callback(self._on_density_reply)

    def _on_density_reply(self, future) -> None:
        reply = future.result()
        if reply is not None and reply.success:
            self._on_grid(reply.grid)
        with self._lock:
            self._density_request = None


def _stamp_key(stamp) -> tuple[int, int]:
    return (stamp.sec, stamp.nanosec)
