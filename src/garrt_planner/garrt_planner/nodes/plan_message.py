"""Translations between messages and the planner core: vessel states in; waypoint sequences, the
plan as nav_msgs/Path and what-if progress out."""

from __future__ import annotations

import math

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path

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


def waypoint_sequence(result: PlanResult, stamp, frame_id: str) -> WaypointSequence:
    msg = status_only(result.status, result.message, stamp, frame_id)
    msg.encounter = int(result.encounter)
    msg.target_mmsi = int(result.target_mmsi)
    msg.waypoints = [
        Waypoint(north=float(w.north), east=float(w.east), acceptance_radius=float(w.acceptance_radius))
        for w in result.waypoints
    ]
    msg.cost = float(result.cost) if math.isfinite(result.cost) else 0.0
    msg.length = float(result.length_m) if math.isfinite(result.length_m) else 0.0
    msg.planning_time = float(result.planning_time_s)
    msg.iterations = int(result.iterations)
    return msg


def status_only(status: int, message: str, stamp, frame_id: str) -> WaypointSequence:
    msg = WaypointSequence(status=int(status), message=message)
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    return msg


def path_message(sequence: WaypointSequence) -> Path:
    """The waypoints as nav_msgs/Path (REP-103: x = east, y = north), each pose facing along the leg
    that leaves it (the last along the leg that ends there); no poses when there are no waypoints."""
    path = Path(header=sequence.header)
    points = [(w.east, w.north) for w in sequence.waypoints]
    for k, (east, north) in enumerate(points):
        a, b = (k, k + 1) if k + 1 < len(points) else (k - 1, k)
        yaw = math.atan2(points[b][1] - points[a][1], points[b][0] - points[a][0]) if a >= 0 else 0.0
        pose = PoseStamped(header=sequence.header)
        pose.pose.position.x, pose.pose.position.y = float(east), float(north)
        pose.pose.orientation.z, pose.pose.orientation.w = math.sin(yaw / 2.0), math.cos(yaw / 2.0)
        path.poses.append(pose)
    return path
