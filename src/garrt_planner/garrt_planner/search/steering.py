"""The curves a ship sails between two tree nodes: turns of the minimum turning radius and straights.

A node is a state: a position and the course the ship holds there. From a state the ship reaches a
point by turning at radius R to the one course that points at it, then sailing straight (a
turn-straight or "CS" curve, Dubins 1957). To arrive at a point on a given course it turns, sails
straight and turns again (turn-straight-turn, "CSC": the four Dubins words LSL, RSR, LSR, RSL).
Every curve starts on the course of the state it leaves, so a plan never turns on the spot.

Conventions: positions are (east, north) metres, courses radians clockwise from north, `side` +1 for
a turn to starboard (clockwise) and -1 to port; a turn's angle is >= 0. The centre of a turn of side
s from position p on course chi is p + s R n(chi), where n(chi) = (cos chi, -sin chi) is the
starboard normal of the course's unit vector u(chi) = (sin chi, cos chi). The loops are compiled
(curve_kernels.py); this module holds the curves as arrays.
"""

from __future__ import annotations

import math

import numpy as np

from garrt_planner.search import curve_kernels as kernels


def unit(course: np.ndarray) -> np.ndarray:
    """(..., 2) unit vectors (east, north) of courses."""
    return np.stack([np.sin(course), np.cos(course)], axis=-1)


def bearing(vectors: np.ndarray) -> np.ndarray:
    """Course of (..., 2) vectors, clockwise from north."""
    return np.arctan2(vectors[..., 0], vectors[..., 1])


def point_rows(point: np.ndarray, k: int) -> np.ndarray:
    """k copies of a point as a (k, 2) array (cheaper than np.broadcast_to on small arrays)."""
    out = np.empty((k, 2))
    out[:] = point
    return out


def max_chord_angle(radius: float, chord_error_m: float) -> float:
    """The largest turned angle of a chord whose sagitta R (1 - cos(a / 2)) is at most chord_error_m."""
    if radius <= chord_error_m:
        return math.pi / 2.0
    return 2.0 * math.acos(1.0 - chord_error_m / radius)


class Curves:
    """k curves of one radius: from a start state, a turn, a straight and a second turn (angle 0 for CS).

    rows (k, 5): side1, turn1 [rad], straight [m], side2, turn2 [rad]; an infinite straight marks a
    curve that does not exist (the target inside the turning circles). Treated as immutable.
    """

    __slots__ = ("start", "course", "rows", "radius", "length")

    def __init__(
        self,
        start: np.ndarray,
        course: np.ndarray,
        rows: np.ndarray,
        radius: float,
        length: np.ndarray | None = None,
    ) -> None:
        self.start, self.course, self.rows, self.radius = start, course, rows, radius
        if length is None:
            length = radius * (rows[:, kernels.TURN1] + rows[:, kernels.TURN2]) + rows[:, kernels.STRAIGHT]
        self.length = length

    def __len__(self) -> int:
        return len(self.course)

    side1 = property(lambda self: self.rows[:, kernels.SIDE1])
    turn1 = property(lambda self: self.rows[:, kernels.TURN1])
    straight = property(lambda self: self.rows[:, kernels.STRAIGHT])
    side2 = property(lambda self: self.rows[:, kernels.SIDE2])
    turn2 = property(lambda self: self.rows[:, kernels.TURN2])

    @property
    def straight_course(self) -> np.ndarray:
        return self.course + self.side1 * self.turn1

    @property
    def end_course(self) -> np.ndarray:
        return self.straight_course + self.side2 * self.turn2

    @classmethod
    def joined(cls, parts: list[Curves]) -> Curves:
        """The curves of several parts, one after the other (all of one radius)."""
        return cls(np.concatenate([p.start for p in parts]), np.concatenate([p.course for p in parts]),
                   np.concatenate([p.rows for p in parts]), parts[0].radius)  # fmt: skip

    def select(self, index: np.ndarray | slice) -> Curves:
        return Curves(
            self.start[index], self.course[index], self.rows[index], self.radius, self.length[index]
        )

    def end(self) -> np.ndarray:
        """(k, 2) end points."""
        return kernels.ends(self.start, self.course, self.rows, self.radius)

    def at(self, s: np.ndarray) -> np.ndarray:
        """(k, 2) points at arc lengths s (k,) along the curves."""
        return kernels.positions_at(self.start, self.course, self.rows, self.radius, np.asarray(s, float))

    def points(self, chord_error_m: float) -> tuple[np.ndarray, np.ndarray]:
        """Polylines along the curves, (k, m, 2), and the arc length at each point, (k, m).

        Each turn is cut into chords whose sagitta is at most `chord_error_m`: the true arc lies within
        that distance outside the polyline."""
        return kernels.polylines(self.start, self.course, self.rows, self.radius,
                                 max_chord_angle(self.radius, chord_error_m))  # fmt: skip

    def discomfort(self, values: np.ndarray, north0: float, east0: float, resolution: float) -> np.ndarray:
        """Integral of (1 - F) ds along each curve for F a grid of `values` (bilinear, 0 outside)."""
        return kernels.discomfort_integrals(self.start, self.course, self.rows, self.radius, values, north0,
                                            east0, resolution)  # fmt: skip


def _states(start: np.ndarray, course: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """k start states as contiguous float arrays (one state is repeated)."""
    start, course = np.asarray(start, float).reshape(-1, 2), np.asarray(course, float).reshape(-1)
    if len(start) != k:
        start = np.repeat(start, k, axis=0)
    if len(course) != k:
        course = np.repeat(course, k)
    return np.ascontiguousarray(start), np.ascontiguousarray(course)


def turn_then_straight(start: np.ndarray, course: np.ndarray, target: np.ndarray, radius: float) -> Curves:
    """The shorter CS curve from each state (start, course) to each target point."""
    target = np.ascontiguousarray(np.asarray(target, float).reshape(-1, 2))
    start, course = _states(start, course, len(target))
    return Curves(
        start, course, kernels.turn_then_straight(start, course, target, float(radius)), float(radius)
    )


def turn_straight_turn(
    start: np.ndarray, course: np.ndarray, target: np.ndarray, target_course: np.ndarray, radius: float
) -> Curves:
    """The shortest CSC curve from each state (start, course) to each state (target, target_course)."""
    target = np.ascontiguousarray(np.asarray(target, float).reshape(-1, 2))
    start, course = _states(start, course, len(target))
    _, target_course = _states(target, target_course, len(target))
    rows = kernels.turn_straight_turn(start, course, target, target_course, float(radius))
    return Curves(start, course, rows, float(radius))


def straights(starts: np.ndarray, ends: np.ndarray) -> Curves:
    """Straight segments from each start to each end, as curves without turns (radius 0)."""
    starts, ends = np.asarray(starts, float).reshape(-1, 2), np.asarray(ends, float).reshape(-1, 2)
    return turn_then_straight(starts, bearing(ends - starts), ends, 0.0)
