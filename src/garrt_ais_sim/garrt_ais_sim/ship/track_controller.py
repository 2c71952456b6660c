"""Track following through waypoints W_i = (N_i, E_i, R_i), by the contract of garrt_msgs/WaypointSequence.

The track is the one garrt_ais_sim.ship.track_geometry builds from the waypoints: straight legs and, at
each inner waypoint, the fillet that starts at the wheel-over point R_i before it. The controller
follows that track element by element with lookahead-based line-of-sight guidance (Fossen 2011,
Handbook of Marine Craft Hydrodynamics and Motion Control, sec. 10.3.2): on a straight of course
alpha the desired course is alpha + atan(-e / Delta), on a turn the tangent's course plus the same
correction, where e is the cross-track error (positive to starboard of the track) and Delta the
lookahead distance. On a turn it also commands the turn's yaw rate U / r as a feed-forward, and it
starts that feed-forward `turn_lead_s` seconds of sailing early: a ship whose yaw rate builds up with
a Nomoto time constant T then turns where the track turns instead of T seconds late.

A new waypoint list (a replan) may arrive at any time: following resumes on the element nearest to
the ship's position (on equal distance the later one), so a plan whose first waypoint lies behind
the ship is not steered back to. The route is finished at the end of its last leg.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from garrt_ais_sim.ship.track_geometry import Arc, Element, Segment, waypoint_track
from garrt_ais_sim.ship.vessel_model import wrap_course

# Consecutive waypoints closer than this make a leg without a direction: they are merged.
MIN_LEG_LENGTH_M = 1e-3


class Waypoint(NamedTuple):
    north: float  # [m]
    east: float  # [m]
    acceptance_radius: float  # [m] the wheel-over distance of the turn at this waypoint


@dataclass(frozen=True)
class TrackProgress:
    """Where the ship is along its route after an update."""

    desired_course: float  # [rad] course to steer, clockwise from north
    yaw_rate_feedforward: float  # [rad/s] the track's turn rate ahead, positive to starboard
    target_index: int  # index (in the given list) of the waypoint being approached
    waypoints_reached: int  # waypoints of the given list passed so far (the start counts as passed)
    cross_track_error: float  # [m] positive to starboard of the track
    distance_to_waypoint: float  # [m] straight-line distance to the waypoint being approached
    distance_remaining: float  # [m] along the track to its end
    finished: bool  # the last waypoint has been reached


def as_waypoints(waypoints: Iterable) -> list[Waypoint]:
    """Waypoints from (north, east, acceptance_radius) triples or objects with those attributes."""
    result = []
    for i, w in enumerate(waypoints):
        if hasattr(w, "north"):
            values = (w.north, w.east, w.acceptance_radius)
        else:
            values = tuple(w)
            if len(values) != 3:
                raise ValueError(f"waypoint {i}: expected (north, east, acceptance_radius), got {w!r}")
        north, east, radius = (float(v) for v in values)
        if not all(math.isfinite(v) for v in (north, east, radius)) or radius < 0.0:
            raise ValueError(f"waypoint {i}: finite north/east and acceptance_radius >= 0 needed, got {w!r}")
        result.append(Waypoint(north, east, radius))
    if not result:
        raise ValueError("a route needs at least one waypoint")
    return result


def wheel_over_radii(points: np.ndarray, turning_radius: float) -> np.ndarray:
    """Acceptance radii R tan(|dchi| / 2) for a polyline of (north, east) points sailed at this turning
    radius; where a leg is too short for the turns at both ends, each gets half of it (the first and the
    last leg have a turn at one end only: it may take all of it)."""
    points = np.asarray(points, float).reshape(-1, 2)
    radii = np.zeros(len(points))
    if len(points) < 3:
        return radii
    legs = np.diff(points, axis=0)
    courses = np.arctan2(legs[:, 1], legs[:, 0])
    change = np.abs((np.diff(courses) + math.pi) % (2.0 * math.pi) - math.pi)
    shares = np.full(len(legs), 0.5)
    shares[[0, -1]] = 1.0
    room = np.hypot(*legs.T) * shares
    radii[1:-1] = np.minimum(turning_radius * np.tan(np.minimum(change, math.pi - 1e-6) / 2.0),
                             np.minimum(room[:-1], room[1:]))  # fmt: skip
    return radii


class LosController:
    """Follows a waypoint route along the contract's track with line-of-sight guidance."""

    def __init__(self, lookahead_m: float, turn_lead_s: float = 0.0) -> None:
        if not (math.isfinite(lookahead_m) and lookahead_m > 0.0):
            raise ValueError(f"lookahead_m must be positive and finite, got {lookahead_m}")
        if not (math.isfinite(turn_lead_s) and turn_lead_s >= 0.0):
            raise ValueError(f"turn_lead_s must be >= 0, got {turn_lead_s}")
        self.lookahead_m, self.turn_lead_s = lookahead_m, turn_lead_s
        self._elements: list[Element] = []
        self._targets: list[int] = []  # element -> index (in the caller's list) of the waypoint it heads for
        self._active = 0
        self._finished = True
        self._last_course = 0.0
        self._last_point = np.zeros(2)

    @property
    def finished(self) -> bool:
        return self._finished

    def set_waypoints(self, waypoints: Iterable, north: float, east: float) -> None:
        """Follow a new route from the ship's position (north, east); replaces any previous route."""
        given = as_waypoints(waypoints)
        rows, index = [], []
        if len(given) == 1:  # one waypoint: the leg starts where the ship is
            rows.append((north, east, 0.0))
            index.append(-1)
        for i, w in enumerate(given):
            if rows and math.hypot(w.north - rows[-1][0], w.east - rows[-1][1]) < MIN_LEG_LENGTH_M:
                rows[-1], index[-1] = tuple(w), i
            else:
                rows.append(tuple(w))
                index.append(i)
        self._finished = False
        self._last_point = np.array(rows[-1][:2])
        if len(rows) == 1:  # every waypoint at one spot, the ship there or not
            self._elements, self._targets, self._active = [], [index[0]], 0
            self._last_course = wrap_course(math.atan2(rows[0][1] - east, rows[0][0] - north))
            return
        self._elements = waypoint_track(np.array(rows))
        self._targets = _element_targets(self._elements, np.array(rows), index)
        self._active = self._nearest_element(north, east)

    def _nearest_element(self, north: float, east: float) -> int:
        """The element nearest to the point; the later one on equal distance."""
        p = np.array([north, east])
        distance = [_distance(e, p) for e in self._elements]
        return int(len(distance) - 1 - np.argmin(distance[::-1]))

    def update(self, north: float, east: float, speed: float = 0.0) -> TrackProgress:
        """Move along the track as the ship passes its elements; the course (and turn rate) to steer."""
        if not self._targets:
            raise RuntimeError("no route: call set_waypoints first")
        p = np.array([north, east])
        if not self._elements:  # one spot: head for it
            if not self._finished:
                self._last_course = wrap_course(
                    math.atan2(self._last_point[1] - east, self._last_point[0] - north)
                )
            return self._progress(self._last_course, 0.0, 0.0, p, 0.0)
        while (
            not self._finished
            and _errors(self._elements[self._active], p)[2] >= self._elements[self._active].length
        ):
            if self._active == len(self._elements) - 1:
                self._finished = True
            else:
                self._active += 1
        element = self._elements[self._active]
        course_along, cross_track, along = _errors(element, p)
        feedforward = 0.0
        if self._finished:
            course = self._last_course
        else:
            course = wrap_course(course_along + math.atan(-cross_track / self.lookahead_m))
            feedforward = speed * self._curvature_ahead(along + speed * self.turn_lead_s)
        self._last_course = course
        remaining = max(element.length - along, 0.0) + sum(
            e.length for e in self._elements[self._active + 1 :]
        )
        return self._progress(course, feedforward, cross_track, p, 0.0 if self._finished else remaining)

    def _curvature_ahead(self, along: float) -> float:
        """The curvature [rad/m, positive to starboard] of the track `along` metres past the start of the
        active element."""
        k = self._active
        while k < len(self._elements) and along > self._elements[k].length:
            along -= self._elements[k].length
            k += 1
        if k == len(self._elements) or not isinstance(self._elements[k], Arc):
            return 0.0
        return self._elements[k].side / self._elements[k].radius

    def _progress(self, course: float, feedforward: float, cross_track: float, p: np.ndarray, remaining: float) -> TrackProgress:  # fmt: skip
        target = self._targets[min(self._active, len(self._targets) - 1)]
        reached = target + (1 if self._finished else 0)
        waypoint = self._last_point if self._finished or not self._elements else self._target_point()
        return TrackProgress(course, feedforward, target, reached, float(cross_track), float(math.dist(p, waypoint)),
                             remaining, self._finished)  # fmt: skip

    def _target_point(self) -> np.ndarray:
        element = self._elements[self._active]
        return element.end if isinstance(element, Segment) else element.at(np.array([element.length]))[0]


def _element_targets(elements: list[Element], rows: np.ndarray, index: list[int]) -> list[int]:
    """For each element, the caller's index of the waypoint it leads to: a leg's straight heads for the
    waypoint at its end; a turn at a waypoint has passed it (its wheel-over point) and heads for the next."""
    targets, corner = [], 1
    for element in elements:
        if isinstance(element, Arc):
            corner += 1
            targets.append(index[min(corner, len(index) - 1)])
            continue
        # the straight heads for the first waypoint at or beyond its end
        while corner < len(rows) - 1 and np.hypot(*(rows[corner, :2] - element.end)) > rows[corner, 2] + 1e-6:
            corner += 1
        targets.append(index[corner])
    return targets


def _errors(element: Element, p: np.ndarray) -> tuple[float, float, float]:
    """Path course at the ship's projection, cross-track error (positive to starboard) and distance along."""
    if isinstance(element, Segment):
        d = p - element.start
        c, s = math.cos(element.course), math.sin(element.course)
        return element.course, -d[0] * s + d[1] * c, d[0] * c + d[1] * s
    offset = p - element.centre
    # the ship's bearing from the centre, turned back to where on the turn it is
    bearing = math.atan2(offset[1], offset[0])
    start_bearing = element.start_course - element.side * math.pi / 2.0
    turned = ((bearing - start_bearing) * element.side) % (2.0 * math.pi)
    if turned > math.pi + element.angle / 2.0:  # behind the start of the turn
        turned -= 2.0 * math.pi
    course = element.start_course + element.side * turned
    radial = math.hypot(*offset)
    return course, element.side * (element.radius - radial), element.radius * turned


def _distance(element: Element, p: np.ndarray) -> float:
    """Distance from the point to the element: across it where the point is abreast, else to its nearer end."""
    _, cross_track, along = _errors(element, p)
    if 0.0 <= along <= element.length:
        return abs(cross_track)
    ends = element.at(np.array([0.0, element.length]))
    return float(np.min(np.hypot(*(ends - p).T)))
