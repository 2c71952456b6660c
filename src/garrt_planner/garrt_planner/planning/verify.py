"""An independent check of a plan against the raw chart and the targets' motion.

It shares only the rule definitions with the planner (draught + clearance, the 8 L x 3.2 L domain,
the numbers of `ColregsParameters`, the names of `Encounter`), never its geometry, closed forms or
classification: the navigable area is rebuilt from the chart WITHOUT simplification, every leg must
be covered by it, and the turn at every waypoint must fit its legs. The own ship and the targets
come from the scenario's own lat/lon, degrees and knots; the verifier decides each target's
COLREGs obligation with its own geometry from rules 13-15 (`encounter_by_the_rules`), checks that
a NO_RISK or STAND_ON status is what the rules give, and samples the own ship densely in time
(`TIME_STEP_S`) against every target's ellipse and passing side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from garrt_ais_sim.ais_records import KNOT_M_S
from garrt_enc.local_frame import LocalFrame
from garrt_enc.navigable_area import NavigableArea
from garrt_planner.encounter.colregs import GIVE_WAY, ColregsParameters, Encounter
from garrt_planner.encounter.kinematics import OwnShip, Vessel
from garrt_planner.encounter.target_domain import DOMAIN_LENGTH_FACTOR, DOMAIN_WIDTH_FACTOR
from garrt_planner.planning.scenario import GeoVessel, Scenario, load_area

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


def _bearing_from_bow(observer: Vessel, other: Vessel) -> float:
    """Angle [rad, -pi..pi] from the observer's heading to its line of sight to `other`, clockwise
    (starboard) positive: from the cross and dot products of the heading and the sight line."""
    heading_e, heading_n = math.sin(observer.course), math.cos(observer.course)
    sight_e, sight_n = other.east - observer.east, other.north - observer.north
    return math.atan2(heading_n * sight_e - heading_e * sight_n, heading_e * sight_e + heading_n * sight_n)


def _closest_approach(own: Vessel, target: Vessel) -> tuple[float, float, float]:
    """(distance at, time to the closest point of approach, range rate now) on constant velocities."""
    de, dn = target.east - own.east, target.north - own.north
    ve = target.speed * math.sin(target.course) - own.speed * math.sin(own.course)
    vn = target.speed * math.cos(target.course) - own.speed * math.cos(own.course)
    speed_sq, closing = ve * ve + vn * vn, de * ve + dn * vn
    t = -closing / speed_sq if speed_sq > 1e-12 else 0.0
    return math.hypot(de + t * ve, dn + t * vn), t, closing / max(math.hypot(de, dn), 1e-9)


def encounter_by_the_rules(own: Vessel, target: Vessel, rules: ColregsParameters) -> Encounter:
    """The own ship's obligation towards one target; NONE without risk of collision.

    Risk: the closest approach within `tcpa_max_s` (ahead in time) and `dcpa_max_m`. Rule 13 first,
    seen from both ships: the one coming up (range closing) from more than `overtaking_sector_deg`
    off the other's bow overtakes (the own ship on the limit assumes it does, 13(c)). Rule 14: the
    target within `head_on_bearing_deg` of the bow on a course within `reciprocal_tolerance_deg` of
    reciprocal. Rule 15: a crossing; give way to a target on the starboard side.
    """
    dcpa, tcpa, range_rate = _closest_approach(own, target)
    if not (0.0 <= tcpa <= rules.tcpa_max_s and dcpa <= rules.dcpa_max_m):
        return Encounter.NONE
    sector = math.radians(rules.overtaking_sector_deg)
    target_seen, own_seen = _bearing_from_bow(own, target), _bearing_from_bow(target, own)
    if range_rate < 0.0 and abs(own_seen) >= sector:
        return Encounter.OVERTAKING
    if range_rate < 0.0 and abs(target_seen) > sector:
        return Encounter.OVERTAKEN
    off_reciprocal = abs(math.remainder(target.course - own.course - math.pi, 2.0 * math.pi))
    if abs(target_seen) <= math.radians(rules.head_on_bearing_deg) and off_reciprocal <= math.radians(
        rules.reciprocal_tolerance_deg
    ):
        return Encounter.HEAD_ON
    return Encounter.CROSSING_GIVE_WAY if target_seen >= 0.0 else Encounter.CROSSING_STAND_ON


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


def check_domains(
    positions: np.ndarray, times: np.ndarray, leg: np.ndarray, targets: list[Vessel]
) -> list[Violation]:
    """The own ship, sampled at `times` (leg index `leg`), never strictly inside a target's ellipse."""
    out = []
    for target in targets:
        ahead, starboard = _in_target_frame(positions, times, target)
        a, b = 0.5 * DOMAIN_LENGTH_FACTOR * target.length, 0.5 * DOMAIN_WIDTH_FACTOR * target.length
        inside = np.flatnonzero((ahead / a) ** 2 + (starboard / b) ** 2 < 1.0 - 1e-9)
        if len(inside):
            k = inside[0]
            out.append(Violation("domain", f"inside the comfort zone of target {target.mmsi} at t = {times[k]:.1f} s",
                                 int(leg[k])))  # fmt: skip
    return out


def check_sides(
    positions: np.ndarray,
    times: np.ndarray,
    leg: np.ndarray,
    targets: list[Vessel],
    encounters: list[Encounter],
    rules: ColregsParameters,
) -> list[Violation]:
    """The passing sides of the give-way targets wherever the sampled own ship crosses their axes."""
    out = []
    for target, encounter in zip(targets, encounters, strict=True):
        ahead, starboard = _in_target_frame(positions, times, target)
        if encounter == Encounter.HEAD_ON:  # abeam of the target: it must be on its port side
            value, where = _side_crossings(ahead, starboard)
            bad = np.flatnonzero(value >= 0.0)
            rule = "head-on: passes the target on its starboard side (must be port to port)"
        elif encounter == Encounter.CROSSING_GIVE_WAY:  # across its track: not close ahead of it
            value, where = _side_crossings(starboard, ahead)
            bad = np.flatnonzero((value >= 0.0) & (value <= rules.crossing_ahead_limit_m))
            rule = (f"crossing give-way: crosses less than {rules.crossing_ahead_limit_m:.0f} m ahead of the "
                    "target (must pass astern or farther ahead)")  # fmt: skip
        else:
            continue
        if len(bad):
            k = where[bad[0]]
            out.append(
                Violation("colregs", f"target {target.mmsi} {rule} at t = {times[k]:.1f} s", int(leg[k]))
            )
    return out


def check_status(status: str, targets: list[Vessel], encounters: list[Encounter]) -> list[Violation]:
    """NO_RISK needs no target at risk; STAND_ON needs every target at risk to keep out of the own ship's way."""
    out = []
    for target, encounter in zip(targets, encounters, strict=True):
        if status == "NO_RISK" and encounter != Encounter.NONE:
            out.append(
                Violation("colregs", f"status NO_RISK but target {target.mmsi} is at risk ({encounter.name})")
            )
        if status == "STAND_ON" and encounter in GIVE_WAY:
            out.append(Violation("colregs", f"status STAND_ON but the own ship must give way to target "
                                            f"{target.mmsi} ({encounter.name})"))  # fmt: skip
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
    rules: ColregsParameters | None = None,
) -> list[Violation]:
    """Every violation of a path (local-frame (k, 2) points) sailed by the own ship from t = 0.

    `rules`: the COLREGs sectors and thresholds the plan was made with (default: the defaults)."""
    rules = rules or ColregsParameters()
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
    encounters = [encounter_by_the_rules(own, target, rules) for target in targets]
    out += check_status(status, targets, encounters)
    if status != "STAND_ON":  # a stand-on vessel keeps course and speed: the others keep clear
        positions, times, leg = _sample_path(points, own.speed)
        out += check_domains(positions, times, leg, targets)
        out += check_sides(positions, times, leg, targets, encounters, rules)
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
    own, targets, goal = scenario_in_frame(scenario, area.frame)
    points = np.column_stack(area.frame.to_local(lon, lat))
    return verify_points(points, own, goal, area.geometry, targets, status)


def scenario_in_frame(
    scenario: Scenario, frame: LocalFrame
) -> tuple[OwnShip, list[Vessel], tuple[float, float]]:
    """The scenario's own ship, targets and goal from its lat/lon, degrees and knots, in the chart's frame."""

    def placed(v: GeoVessel) -> tuple[float, float, float, float, float]:
        east, north = frame.to_local(v.lon, v.lat)
        return float(east), float(north), math.radians(v.course_deg), v.speed_kn * KNOT_M_S, v.length_m

    o = scenario.own_ship
    own = OwnShip(*placed(o), 0, o.draught_m, o.turning_radius_m)
    goal_east, goal_north = frame.to_local(scenario.goal[1], scenario.goal[0])
    return own, [Vessel(*placed(t), t.mmsi) for t in scenario.targets], (float(goal_east), float(goal_north))
