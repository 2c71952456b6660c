"""Translations between garrt_msgs and the planner core: vessel states in, waypoint sequences out."""

from __future__ import annotations

import math

from garrt_msgs.msg import VesselState, Waypoint, WaypointSequence
from garrt_planner.encounter.kinematics import OwnShip, Vessel
from garrt_planner.planning.planner import PlanResult


def vessel_from_message(msg: VesselState) -> Vessel:
    return Vessel(msg.east, msg.north, msg.course, msg.speed, msg.length, int(msg.mmsi))


def own_ship_from_message(
    msg: VesselState, length_m: float, draught_m: float, turning_radius_m: float
) -> OwnShip:
    """The own ship; its length and draught from the message when given there, else the parameters."""
    length = msg.length if math.isfinite(msg.length) and msg.length > 0 else length_m
    draught = msg.draught if math.isfinite(msg.draught) and msg.draught > 0 else draught_m
    return OwnShip(
        msg.east, msg.north, msg.course, msg.speed, length, int(msg.mmsi), draught, turning_radius_m
    )


def waypoint_sequence(result: PlanResult, stamp=None) -> WaypointSequence:
    msg = WaypointSequence()
    msg.header.frame_id = "map"
    if stamp is not None:
        msg.header.stamp = stamp
    msg.status = int(result.status)
    msg.message = result.message
    msg.encounter = int(result.encounter)
    msg.target_mmsi = int(result.target_mmsi)
    msg.waypoints = [
        Waypoint(north=float(w.north), east=float(w.east), acceptance_radius=float(w.acceptance_radius))
        for w in result.waypoints
    ]
    msg.turning_radius = float(result.turning_radius_m) if math.isfinite(result.turning_radius_m) else 0.0
    msg.lateral_margin = float(result.lateral_margin_m) if math.isfinite(result.lateral_margin_m) else 0.0
    msg.cost = float(result.cost) if math.isfinite(result.cost) else 0.0
    msg.length = float(result.length_m) if math.isfinite(result.length_m) else 0.0
    msg.planning_time = float(result.planning_time_s)
    msg.iterations = int(result.iterations)
    return msg


def status_only(status: int, message: str, stamp=None) -> WaypointSequence:
    msg = WaypointSequence(status=status, message=message)
    msg.header.frame_id = "map"
    if stamp is not None:
        msg.header.stamp = stamp
    return msg
