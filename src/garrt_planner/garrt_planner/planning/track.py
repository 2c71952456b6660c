"""A plan's track (the curves the own ship sails) and its corners (the waypoints a track controller follows).

The contract with the track controller (documented in garrt_msgs/msg/WaypointSequence.msg): waypoints
W_0 .. W_n with acceptance radii R_i, W_0 the own ship's position; the first leg lies along its
current course. At each W_i (0 < i < n) the ship starts to turn when it is R_i short of W_i along
the leg (the wheel-over point), turns at the plan's turning radius R onto the next leg, and is on that
leg R_i past W_i. So R_i = R tan(|dchi_i| / 2), the fillet of the corner, and consecutive wheel-over
points never overlap: |W_i W_i+1| >= R_i + R_i+1. A turn of more than MAX_CORNER_TURN is split into
equal corners, so every waypoint lies near the track (at most R (1 / cos 45 deg - 1) from it).
"""

from __future__ import annotations

import math

import numpy as np

from garrt_planner.search.steering import Curves, bearing, turn_then_straight, unit

MAX_CORNER_TURN = math.pi / 2.0
ZERO_M = 1e-6  # lengths and angles below this are none


def _pieces(curves: Curves) -> list[tuple[str, float, float]]:
    """The track as a list of ("turn", side, angle) and ("straight", 0, length), merged and without empties."""
    out: list[tuple[str, float, float]] = []
    for i in range(len(curves)):
        for kind, side, value in (
            ("turn", curves.side1[i], curves.turn1[i]),
            ("straight", 0.0, curves.straight[i]),
            ("turn", curves.side2[i], curves.turn2[i]),
        ):
            if value <= ZERO_M:
                continue
            if out and out[-1][0] == kind and out[-1][1] == side:
                out[-1] = (kind, side, out[-1][2] + value)
            else:
                out.append((kind, float(side), float(value)))
    return out


def track_corners(curves: Curves) -> tuple[np.ndarray, np.ndarray]:
    """The waypoints of a track: (k, 2) [east, north] points and (k,) wheel-over distances.

    The first point is the track's start, the last its end; both have a wheel-over distance of 0.
    """
    radius = curves.radius
    position, course = curves.start[0].astype(float), float(curves.course[0])
    points, wheel_over = [position.copy()], [0.0]
    for kind, side, value in _pieces(curves):
        if kind == "straight":
            position = position + value * unit(np.array(course))
            continue
        parts = max(1, math.ceil(value / MAX_CORNER_TURN - 1e-9))
        part = value / parts
        distance = radius * math.tan(part / 2.0)
        for _ in range(parts):
            points.append(position + distance * unit(np.array(course)))
            wheel_over.append(distance)
            centre = position + side * radius * np.array([math.cos(course), -math.sin(course)])
            course += side * part
            position = centre - side * radius * np.array([math.cos(course), -math.sin(course)])
    points.append(position)
    wheel_over.append(0.0)
    return np.array(points), np.array(wheel_over)


def fillet_track(start: np.ndarray, course: float, corners: np.ndarray, radius: float) -> Curves | None:
    """The track a ship at `start` on `course` sails through corners W_1 .. W_n by the contract above.

    It turns from its course towards W_1, then at each corner W_i onto the leg to W_i+1 by the fillet
    of radius `radius`. None when it cannot: W_1 inside its turning circles, a leg too short for the
    turns at its ends, or a corner of 180 degrees.
    """
    corners = np.asarray(corners, float).reshape(-1, 2)
    if not len(corners):
        return None
    first = turn_then_straight(np.asarray(start, float), np.array([course]), corners[:1], radius)
    if not np.isfinite(first.straight[0]):
        return None
    legs = np.diff(corners, axis=0)  # W_i -> W_i+1
    leg_courses = bearing(legs)
    incoming = np.concatenate([first.straight_course, leg_courses[:-1]])[: len(legs)]
    turns = np.mod(leg_courses - incoming + math.pi, 2.0 * math.pi) - math.pi
    if np.any(np.abs(turns) >= math.pi - ZERO_M):
        return None
    wheel_over = radius * np.tan(np.abs(turns) / 2.0)
    before = np.concatenate([wheel_over, [0.0]])  # the fillet ending each straight
    after = np.concatenate([[0.0], wheel_over])  # the fillet starting it
    straights = np.concatenate([first.straight, np.hypot(*legs.T)]) - before - after
    if np.any(straights < -ZERO_M):
        return None
    sides = np.concatenate([np.sign(turns), [1.0]])
    n = len(corners)
    rows = np.column_stack([
        np.concatenate([first.side1, np.ones(n - 1)]), np.concatenate([first.turn1, np.zeros(n - 1)]),
        np.maximum(straights, 0.0), np.where(sides == 0.0, 1.0, sides), np.concatenate([np.abs(turns), [0.0]]),
    ])  # fmt: skip
    return _chained(rows, np.asarray(start, float), course, radius)


def _chained(rows: np.ndarray, start: np.ndarray, course: float, radius: float) -> Curves:
    """Curves of these rows, each starting where the previous one ends."""
    starts, courses = np.zeros((len(rows), 2)), np.zeros(len(rows))
    for i in range(len(rows)):
        starts[i], courses[i] = start, course
        piece = Curves(starts[i : i + 1], courses[i : i + 1], rows[i : i + 1], radius)
        start, course = piece.end()[0], float(piece.end_course[0])
    return Curves(starts, courses, rows, radius)


def track_times(curves: Curves, speed: float) -> np.ndarray:
    """Time [s] at the start of each curve, sailed at constant speed from t = 0."""
    return np.concatenate([[0.0], np.cumsum(curves.length)[:-1]]) / speed


def track_polyline(curves: Curves, chord_error_m: float = 1.0) -> np.ndarray:
    """(m, 2) [east, north] points along a whole track, its turns within chord_error_m."""
    points, _ = curves.points(chord_error_m)
    flat = points.reshape(-1, 2)
    keep = np.concatenate([[True], np.hypot(*np.diff(flat, axis=0).T) > ZERO_M])
    return flat[keep]
