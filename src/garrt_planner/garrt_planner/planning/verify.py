"""An independent check of a plan against the raw chart and the targets' motion.

It shares only the rule definitions with the planner (draught + clearance, the 8 L x 3.2 L domain,
the encounter sectors), never its geometry or closed forms: the navigable area is rebuilt from the
chart WITHOUT simplification, every leg must be covered by it, the own ship's position is sampled
densely in time (`TIME_STEP_S`) against every target's ellipse and passing side, and the turn at
every waypoint must fit its legs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from garrt_enc.navigable_area import NavigableArea
from garrt_planner.encounter.colregs import Encounter, assess
from garrt_planner.encounter.kinematics import OwnShip, Vessel
from garrt_planner.encounter.target_domain import DOMAIN_LENGTH_FACTOR, DOMAIN_WIDTH_FACTOR
from garrt_planner.planning.scenario import Scenario, build_problem, load_area

TIME_STEP_S = 0.5  # own-ship position sampling for the target checks
END_TOLERANCE_M = 1.0  # first waypoint vs own ship, last vs goal
LENGTH_TOLERANCE_M = 1e-6  # legs vs wheel-over distances
CHECKED_STATUSES = ("SUCCESS", "NO_RISK", "STAND_ON")


@dataclass(frozen=True)
class Violation:
    kind: str  # "plan", "start", "goal", "water", "domain", "colregs", "turn"
    message: str
    leg: int | None = None  # index of the leg (waypoint i -> i + 1), when it applies

    def __str__(self) -> str:
        where = f" (leg {self.leg})" if self.leg is not None else ""
        return f"{self.kind}{where}: {self.message}"


def _sample_path(points: np.ndarray, speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions every TIME_STEP_S along the path, their times and their leg indices."""
    legs = np.linalg.norm(np.diff(points, axis=0), axis=1)
    arrival = np.concatenate([[0.0], np.cumsum(legs)]) / speed
    times = np.append(np.arange(0.0, arrival[-1], TIME_STEP_S), arrival[-1])
    leg = np.clip(np.searchsorted(arrival, times, side="right") - 1, 0, len(legs) - 1)
    frac = np.where(
        legs[leg] > 0, (times - arrival[leg]) * speed / np.where(legs[leg] > 0, legs[leg], 1.0), 0.0
    )
    positions = points[leg] + frac[:, None] * (points[leg + 1] - points[leg])
    return positions, times, leg


def _in_target_frame(
    positions: np.ndarray, times: np.ndarray, target: Vessel
) -> tuple[np.ndarray, np.ndarray]:
    """(ahead, starboard) of each own-ship position relative to the target at that time."""
    sin_c, cos_c = math.sin(target.course), math.cos(target.course)
    de = positions[:, 0] - (target.east + target.speed * sin_c * times)
    dn = positions[:, 1] - (target.north + target.speed * cos_c * times)
    return de * sin_c + dn * cos_c, de * cos_c - dn * sin_c


def _side_crossings(crossing: np.ndarray, other: np.ndarray) -> np.ndarray:
    """The other coordinate, interpolated, wherever the crossing coordinate changes sign."""
    c0, c1 = crossing[:-1], crossing[1:]
    change = np.flatnonzero(np.sign(c0) * np.sign(c1) <= 0.0)
    denom = c0[change] - c1[change]
    s = np.where(denom != 0.0, c0[change] / np.where(denom != 0.0, denom, 1.0), 0.0)
    return other[change] + s * (other[change + 1] - other[change]), change


def check_targets(
    points: np.ndarray, own: OwnShip, targets: list[Vessel], encounters: list[Encounter]
) -> list[Violation]:
    out = []
    positions, times, leg = _sample_path(points, own.speed)
    for target, encounter in zip(targets, encounters, strict=True):
        ahead, starboard = _in_target_frame(positions, times, target)
        a, b = 0.5 * DOMAIN_LENGTH_FACTOR * target.length, 0.5 * DOMAIN_WIDTH_FACTOR * target.length
        inside = np.flatnonzero((ahead / a) ** 2 + (starboard / b) ** 2 < 1.0 - 1e-9)
        if len(inside):
            k = inside[0]
            out.append(Violation("domain", f"inside the comfort zone of target {target.mmsi} at t = {times[k]:.1f} s",
                                 int(leg[k])))  # fmt: skip
        if encounter == Encounter.HEAD_ON:  # abeam of the target: it must be on its port side
            value, where = _side_crossings(ahead, starboard)
            rule = "head-on: passes the target on its starboard side (must be port to port)"
        elif encounter == Encounter.CROSSING_GIVE_WAY:  # crossing its track: must be astern
            value, where = _side_crossings(starboard, ahead)
            rule = "crossing give-way: crosses ahead of the target (must pass astern)"
        else:
            continue
        bad = np.flatnonzero(value >= 0.0)
        if len(bad):
            k = where[bad[0]]
            out.append(
                Violation("colregs", f"target {target.mmsi} {rule} at t = {times[k]:.1f} s", int(leg[k]))
            )
    return out


def check_turns(points: np.ndarray, own: OwnShip) -> list[Violation]:
    legs = np.diff(points, axis=0)
    courses = np.arctan2(legs[:, 0], legs[:, 1])
    previous = np.concatenate([[own.course], courses[:-1]])
    change = np.abs((courses - previous + math.pi) % (2.0 * math.pi) - math.pi)
    wheel_over = np.append(own.turning_radius * np.tan(change / 2.0), 0.0)
    lengths = np.linalg.norm(legs, axis=1)
    out = []
    for i in np.flatnonzero(lengths + LENGTH_TOLERANCE_M < wheel_over[:-1] + wheel_over[1:]):
        out.append(Violation("turn", f"leg of {lengths[i]:.0f} m is shorter than the wheel-over distances "
                                     f"{wheel_over[i]:.0f} + {wheel_over[i + 1]:.0f} m of its turns", int(i)))  # fmt: skip
    return out


def check_water(points: np.ndarray, water: BaseGeometry) -> list[Violation]:
    shapely.prepare(water)
    lines = shapely.linestrings(np.stack([points[:-1], points[1:]], axis=1))
    return [
        Violation("water", "leaves the navigable area of the unsimplified chart", int(i))
        for i in np.flatnonzero(~shapely.covers(water, lines))
    ]


def verify_points(
    points: np.ndarray,
    own: OwnShip,
    goal: tuple[float, float],
    water: BaseGeometry,
    targets: list[Vessel],
    status: str = "SUCCESS",
) -> list[Violation]:
    """Every violation of a path (local-frame (k, 2) points) sailed by the own ship from t = 0."""
    points = np.asarray(points, float)
    out = []
    start_gap, goal_gap = (
        np.hypot(*(points[0] - own.position)),
        np.hypot(*(points[-1] - np.asarray(goal, float))),
    )
    if start_gap > END_TOLERANCE_M:
        out.append(Violation("start", f"first waypoint is {start_gap:.1f} m from the own ship"))
    if goal_gap > END_TOLERANCE_M:
        out.append(Violation("goal", f"last waypoint is {goal_gap:.1f} m from the goal"))
    out += check_water(points, water)
    out += check_turns(points, own)
    if status != "STAND_ON":  # a stand-on vessel keeps course and speed: the others keep clear
        out += check_targets(points, own, targets, [a.encounter for a in assess(own, targets)])
    return out


def verify_plan(scenario: Scenario, plan: dict, area: NavigableArea | None = None) -> list[Violation]:
    """Every violation of a PLAN.json document (as a dict) in its scenario; [] when the plan is clean.

    `area`: the unsimplified navigable area when already built (otherwise rebuilt from the chart).
    """
    status = plan.get("status")
    waypoints = plan.get("waypoints") or []
    if status not in CHECKED_STATUSES:
        return [Violation("plan", f"status {status}: the plan has no path to follow")]
    if len(waypoints) < 2:
        return [Violation("plan", f"status {status} but {len(waypoints)} waypoint(s)")]
    try:
        lon = np.array([w["lon"] for w in waypoints], float)
        lat = np.array([w["lat"] for w in waypoints], float)
    except (KeyError, TypeError, ValueError) as error:
        return [Violation("plan", f"waypoints need numeric lat and lon: {error}")]
    if not (np.isfinite(lon).all() and np.isfinite(lat).all()):
        return [Violation("plan", "a waypoint has a null, NaN or infinite lat or lon")]
    area = area if area is not None else load_area(scenario, simplify=False)
    problem = build_problem(scenario, area)
    points = np.column_stack(area.frame.to_local(lon, lat))
    return verify_points(points, problem.own_ship, problem.goal, area.geometry, problem.targets, status)
