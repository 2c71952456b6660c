"""Which edges and paths the own ship may sail: water, target domains over time, COLREGs sides, turns.

Every edge is checked exactly: `shapely.covers` of the segment by the prepared navigable geometry
(never points along it), the target domains and passing-side rules in closed form on the edge's
time interval (the own ship sails at constant speed from t = 0 at the start).

Turns: a track controller starts turning a wheel-over distance R_min * tan(dchi / 2) before a
waypoint with course change dchi and finishes as far after it, so each leg must be at least the sum
of the wheel-over distances at its two ends; the first leg starts with the turn from the current course.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from garrt_enc.navigable_area import NavigableArea
from garrt_planner.encounter.colregs import SideRule
from garrt_planner.encounter.kinematics import OwnShip, TargetSet, Vessel, arrival_times, headings, wrap_angle
from garrt_planner.encounter.target_domain import edges_enter_domains, semi_axes_of


def wheel_over_distance(turning_radius: float, course_change: np.ndarray | float) -> np.ndarray:
    """R_min * tan(|dchi| / 2): the distance before (and after) a waypoint that a turn needs."""
    half = np.abs(np.asarray(course_change, float)) / 2.0
    return np.where(
        half < math.pi / 2.0, turning_radius * np.tan(np.minimum(half, math.pi / 2.0 - 1e-12)), np.inf
    )


def turn_wheel_overs(points: np.ndarray, initial_course: float, turning_radius: float) -> np.ndarray:
    """Wheel-over distance at each vertex of a path: the first from the current course, none at the goal."""
    legs = headings(points[:-1], points[1:])
    incoming = np.concatenate([[initial_course], legs[:-1]])
    return np.concatenate([wheel_over_distance(turning_radius, wrap_angle(legs - incoming)), [0.0]])


def legs_fit_turns(points: np.ndarray, initial_course: float, turning_radius: float) -> np.ndarray:
    """True for each leg long enough for the wheel-over distances at both of its ends."""
    wheel_over = turn_wheel_overs(points, initial_course, turning_radius)
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    return lengths >= wheel_over[:-1] + wheel_over[1:]


@dataclass
class Feasibility:
    """The constraints of one planning problem; the planner's `Feasible`."""

    area: NavigableArea
    own_ship: OwnShip
    targets: list[Vessel] = field(default_factory=list)  # every target's domain is kept clear
    side_rules: list[SideRule] = field(default_factory=list)  # passing sides of give-way targets
    domain_margin_m: float = 0.0  # added to both semi-axes of every comfort zone

    def __post_init__(self) -> None:
        self.target_set = TargetSet(self.targets)
        self.semi_axes = semi_axes_of(self.target_set) + self.domain_margin_m
        self.time_dependent = bool(self.targets)

    def in_water(self, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
        return self.area.covers_segments(starts, ends)

    def clear_of_targets(
        self, starts: np.ndarray, ends: np.ndarray, t0: np.ndarray, t1: np.ndarray
    ) -> np.ndarray:
        """True for each edge sailed over [t0, t1] that enters no domain and breaks no side rule."""
        a, b = self.target_set.body_motion(np.atleast_2d(starts), np.atleast_2d(ends), t0, t1)
        ok = ~edges_enter_domains(a, b, self.semi_axes).any(axis=0)
        for rule in self.side_rules:
            ok &= ~rule.violated(a[rule.target_index], b[rule.target_index])
        return ok

    def edges(self, starts: np.ndarray, ends: np.ndarray, t0: np.ndarray, t1: np.ndarray) -> np.ndarray:
        """Water and targets together (turns depend on the neighbouring edges: see `path`)."""
        ok = self.in_water(starts, ends)
        if self.time_dependent and ok.any():
            ok[ok] = self.clear_of_targets(starts[ok], ends[ok], np.asarray(t0)[ok], np.asarray(t1)[ok])
        return ok

    def path(self, points: np.ndarray) -> bool:
        """Every leg of a path from the own ship's position at t = 0, including its turns."""
        points = np.asarray(points, float)
        if len(points) < 2:
            return False
        times = arrival_times(points, self.own_ship.speed)
        ok = self.edges(points[:-1], points[1:], times[:-1], times[1:])
        ok &= legs_fit_turns(points, self.own_ship.course, self.own_ship.turning_radius)
        return bool(ok.all())
