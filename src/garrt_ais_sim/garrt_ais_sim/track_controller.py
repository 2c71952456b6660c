"""Line-of-sight track following through waypoints W_i = (N_i, E_i, R_i).

Guidance law: lookahead-based LOS steering (Fossen 2011, Handbook of Marine Craft Hydrodynamics and
Motion Control, sec. 10.3.2). On the leg from W_k to W_k+1 with path course alpha_k the desired course
is chi_d = alpha_k + atan(-e / Delta), where e is the cross-track error (positive to starboard of the
leg) and Delta the lookahead distance.

Waypoint switching: W_k+1 counts as reached when the ship is inside its acceptance radius R_k+1, or
when it has passed the plane normal to the leg through W_k+1 (along-track distance >= leg length).
The second rule keeps a ship that misses the circle (a current, a wide turn) from circling back.
The route is finished when its last waypoint is reached.

A new waypoint list (a replan) may arrive at any time: following resumes on the leg nearest to the
ship's position (on equal distance the later leg), so a plan whose first waypoint lies behind the ship
is not steered back to.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from garrt_ais_sim.vessel_model import wrap_angle

# Consecutive waypoints closer than this make a leg without a direction: they are merged.
MIN_LEG_LENGTH_M = 1e-3


class Waypoint(NamedTuple):
    north: float  # [m]
    east: float  # [m]
    acceptance_radius: float  # [m]


@dataclass(frozen=True)
class TrackProgress:
    """Where the ship is along its route after an update."""

    desired_course: float  # [rad] course to steer, clockwise from north
    target_index: int  # index (in the given list) of the waypoint being approached
    waypoints_reached: int  # waypoints of the given list passed so far (the start counts as passed)
    cross_track_error: float  # [m] positive to starboard of the active leg
    distance_to_waypoint: float  # [m] straight-line distance to the waypoint being approached
    distance_remaining: float  # [m] to the waypoint being approached, then along the remaining legs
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


class LosController:
    """Follows a waypoint route with lookahead-based line-of-sight guidance."""

    def __init__(self, lookahead_m: float) -> None:
        if not (math.isfinite(lookahead_m) and lookahead_m > 0.0):
            raise ValueError(f"lookahead_m must be positive and finite, got {lookahead_m}")
        self.lookahead_m = lookahead_m
        self._points: np.ndarray = np.zeros((0, 3))  # rows north, east, acceptance radius
        self._list_index: list[int] = []  # row -> index in the caller's list (-1: the ship's start)
        self._target = 0  # row of the waypoint being approached
        self._finished = True
        self._last_course = 0.0

    @property
    def finished(self) -> bool:
        return self._finished

    def set_waypoints(self, waypoints: Iterable, north: float, east: float) -> None:
        """Follow a new route from the ship's position (north, east); replaces any previous route."""
        given = as_waypoints(waypoints)
        rows: list[tuple[float, float, float]] = []
        index: list[int] = []
        if len(given) == 1:  # one waypoint: the leg starts where the ship is
            rows.append((north, east, 0.0))
            index.append(-1)
        for i, w in enumerate(given):
            if rows and math.hypot(w.north - rows[-1][0], w.east - rows[-1][1]) < MIN_LEG_LENGTH_M:
                rows[-1], index[-1] = tuple(w), i
            else:
                rows.append(tuple(w))
                index.append(i)
        self._points = np.array(rows, float)
        self._list_index = index
        self._finished = False
        if len(rows) == 1:  # every waypoint at one spot, the ship elsewhere or not
            self._target = 0
            self._last_course = wrap_angle(math.atan2(rows[0][1] - east, rows[0][0] - north))
            return
        self._target = self._nearest_leg(north, east) + 1

    def _nearest_leg(self, north: float, east: float) -> int:
        """Index of the leg (start row) nearest to the point; the later one on equal distance."""
        starts, ends = self._points[:-1, :2], self._points[1:, :2]
        d = ends - starts
        p = np.array([north, east]) - starts
        fraction = np.clip(np.einsum("ij,ij->i", p, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
        distance = np.hypot(*(p - fraction[:, None] * d).T)
        return int(len(distance) - 1 - np.argmin(distance[::-1]))

    def update(self, north: float, east: float) -> TrackProgress:
        """Switch waypoints as reached and return the course to steer from (north, east)."""
        if self._points.shape[0] == 0:
            raise RuntimeError("no route: call set_waypoints first")
        points = self._points
        while not self._finished and self._reached(north, east):
            if self._target == len(points) - 1:
                self._finished = True
            else:
                self._target += 1
        target = points[self._target]
        to_target = math.hypot(target[0] - north, target[1] - east)
        remaining = to_target + float(np.sum(np.hypot(*np.diff(points[self._target :, :2], axis=0).T)))
        cross_track = 0.0
        if self._finished:
            course = self._last_course
        elif self._target == 0:  # a route of one spot: head straight for it
            course = wrap_angle(math.atan2(target[1] - east, target[0] - north))
        else:
            alpha, cross_track, _, _ = self._leg_errors(north, east)
            course = wrap_angle(alpha + math.atan(-cross_track / self.lookahead_m))
        self._last_course = course
        return TrackProgress(
            desired_course=course,
            target_index=self._list_index[self._target],
            waypoints_reached=self._list_index[self._target] + (1 if self._finished else 0),
            cross_track_error=float(cross_track),
            distance_to_waypoint=to_target,
            distance_remaining=0.0 if self._finished else remaining,
            finished=self._finished,
        )

    def _leg_errors(self, north: float, east: float) -> tuple[float, float, float, float]:
        """Path course, cross-track error, along-track distance and length of the active leg."""
        start, end = self._points[self._target - 1], self._points[self._target]
        dn, de = end[0] - start[0], end[1] - start[1]
        alpha = math.atan2(de, dn)
        pn, pe = north - start[0], east - start[1]
        cross_track = -pn * math.sin(alpha) + pe * math.cos(alpha)
        along_track = pn * math.cos(alpha) + pe * math.sin(alpha)
        return alpha, cross_track, along_track, math.hypot(dn, de)

    def _reached(self, north: float, east: float) -> bool:
        target = self._points[self._target]
        if math.hypot(target[0] - north, target[1] - east) <= target[2]:
            return True
        if self._target == 0:
            return False
        _, _, along_track, length = self._leg_errors(north, east)
        return along_track >= length
