"""The verifier's COLREGs, written from the rules with its own parameters (`RuleParameters`).

- Rule 3 and 18: a target below `min_under_way_kn` or whose AIS navigational status (ITU-R M.1371)
  is at anchor (1), moored (5) or aground (6) is not under way: an OBSTACLE to keep clear of, with
  no passing side and no meaning in its course. Not under command (2), restricted in her ability to
  manoeuvre (3), constrained by her draught (4), engaged in fishing (7) and under sail (8): the own
  ship, power-driven, keeps out of her way (18(a), 18(d)): KEEP_OUT_OF_WAY, whatever the geometry.
- Rule 7: risk of collision when the closest approach on constant velocities lies ahead within
  `risk_tcpa_s` and comes within `risk_dcpa_m`.
- Rule 13: a vessel coming up with another from more than 22.5 deg abaft her beam overtakes; in
  doubt she assumes she does (13(c)): the own ship on the limit overtakes.
- Rule 14: the target ahead or nearly ahead (`nearly_ahead_deg`) on a reciprocal or nearly
  reciprocal course (`reciprocal_deg`), showing her masthead lights in line or both sidelights: the
  own ship within `head_on_aspect_deg` of her bow (14(b)); 14(c): in doubt, head-on: within
  `doubt_band_deg` beyond each limit the encounter is taken as head-on.
- Rule 15: otherwise a crossing: the own ship gives way to a target on her starboard side and
  does not cross ahead of it (within `crossing_ahead_m`); with the target to port she stands on.
- Rule 17: a STAND_ON plan keeps course and speed while the give-way vessel is to act; it is held
  to the comfort zones for `stand_on_watch_s`, the time within which the stand-on vessel must see
  whether the other acts and act herself if not.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np
import shapely

from garrt_enc.units import KNOT_M_S
from garrt_planner.verification.ship import Ship, Target

NOT_UNDER_WAY_STATUSES = (1, 5, 6)  # at anchor, moored, aground
KEEP_OUT_OF_WAY_STATUSES = (2, 3, 4, 7, 8)  # NUC, RAM, constrained by draught, fishing, sailing
ZONE_LENGTH_PER_L, ZONE_WIDTH_PER_L = 8.0, 3.2  # Hansen et al. (2013): an 8 L x 3.2 L ellipse, centred
ZONE_VERTICES = 4096  # the ellipse's polygon lies within a few mm inside it for ships up to 400 m
RULE13_ABAFT_DEG = 112.5  # 22.5 deg abaft the beam


class Obligation(Enum):
    NONE = "no risk of collision"
    HEAD_ON = "head-on (rule 14): alter to starboard, pass port to port"
    GIVE_WAY = "crossing, target to starboard (rule 15): keep out of her way, not ahead of her"
    OVERTAKING = "overtaking (rule 13): keep out of her way"
    STAND_ON = "crossing, target to port, or being overtaken (rules 13, 15, 17): stand on"
    KEEP_OUT_OF_WAY = "rule 18: her navigational status asks the own ship to keep out of her way"
    OBSTACLE = "not under way (at anchor, moored, aground or stopped): keep clear of her"


MUST_ACT = (Obligation.HEAD_ON, Obligation.GIVE_WAY, Obligation.OVERTAKING, Obligation.KEEP_OUT_OF_WAY,
            Obligation.OBSTACLE)  # fmt: skip


@dataclass(frozen=True)
class RuleParameters:
    """The verifier's thresholds; each a reading of a rule's words, documented in docs/verifier.md."""

    risk_dcpa_m: float = 1852.0  # rule 7: a closest approach within 1 nmi ...
    risk_tcpa_s: float = 1200.0  # ... within 20 minutes
    min_under_way_kn: float = 0.5  # below this a vessel makes no way: not under way for the rules
    nearly_ahead_deg: float = 11.25  # 14(b): she is seen ahead or nearly ahead: within a point of the bow
    reciprocal_deg: float = 6.0  # 14(a): on a course within this of reciprocal
    # 14(b): her masthead lights in line, both sidelights seen: the own ship within this of her bow
    # (Annex I 9(a): the sidelights show 1-3 deg across the bow)
    head_on_aspect_deg: float = 6.0
    doubt_band_deg: float = 10.0  # 14(c): this far beyond either limit is still taken as head-on
    crossing_ahead_m: float = 1852.0  # 15: the give-way vessel never crosses her track this close ahead
    # 17: a stand-on plan is sailed only until the give-way vessel's failure to act becomes apparent
    # (17(a)(ii)); its comfort zones are held to for this long, as no plan is sailed for longer unwatched
    stand_on_watch_s: float = 300.0


def _relative_bearing(east: float, north: float, course: float, to_east: float, to_north: float) -> float:
    """Angle [rad, -pi..pi] from a heading to the line of sight, clockwise (starboard) positive."""
    return math.remainder(math.atan2(to_east - east, to_north - north) - course, 2.0 * math.pi)


def closest_approach(own: Ship, target: Target) -> tuple[float, float]:
    """(distance at, time to) the closest point of approach on constant velocities."""
    de, dn = target.east - own.east, target.north - own.north
    ve = target.speed * math.sin(target.course) - own.speed * math.sin(own.course)
    vn = target.speed * math.cos(target.course) - own.speed * math.cos(own.course)
    speed_sq = ve * ve + vn * vn
    t = -(de * ve + dn * vn) / speed_sq if speed_sq > 1e-12 else 0.0
    return math.hypot(de + t * ve, dn + t * vn), t


def under_way(target: Target, rules: RuleParameters) -> bool:
    return (
        target.speed >= rules.min_under_way_kn * KNOT_M_S and target.nav_status not in NOT_UNDER_WAY_STATUSES
    )


def obligation(own: Ship, target: Target, rules: RuleParameters) -> Obligation:
    """What the rules ask of the own ship towards one target at t = 0."""
    if not under_way(target, rules):
        stopped = Target(target.east, target.north, 0.0, 0.0, target.length)  # its course means nothing
        dcpa, tcpa = closest_approach(own, stopped)
        at_risk = 0.0 <= tcpa <= rules.risk_tcpa_s and dcpa <= rules.risk_dcpa_m
        return Obligation.OBSTACLE if at_risk else Obligation.NONE
    dcpa, tcpa = closest_approach(own, target)
    if not (0.0 <= tcpa <= rules.risk_tcpa_s and dcpa <= rules.risk_dcpa_m):
        return Obligation.NONE
    if target.nav_status in KEEP_OUT_OF_WAY_STATUSES:
        return Obligation.KEEP_OUT_OF_WAY
    target_seen = _relative_bearing(own.east, own.north, own.course, target.east, target.north)
    own_seen = _relative_bearing(target.east, target.north, target.course, own.east, own.north)
    abaft = math.radians(RULE13_ABAFT_DEG)
    if abs(own_seen) >= abaft:  # the own ship comes up from abaft her beam (closing: risk above)
        return Obligation.OVERTAKING
    if abs(target_seen) > abaft:
        return Obligation.STAND_ON
    off_reciprocal = math.degrees(abs(math.remainder(target.course - own.course - math.pi, 2.0 * math.pi)))
    doubt = rules.doubt_band_deg
    if (
        abs(math.degrees(target_seen)) <= rules.nearly_ahead_deg + doubt
        and off_reciprocal <= rules.reciprocal_deg + doubt
        and abs(math.degrees(own_seen)) <= rules.head_on_aspect_deg + doubt
    ):
        return Obligation.HEAD_ON
    return Obligation.GIVE_WAY if target_seen >= 0.0 else Obligation.STAND_ON


def in_target_frame(positions: np.ndarray, times: np.ndarray, target: Target) -> np.ndarray:
    """(n, 2) [ahead, starboard] of (n, 2) [east, north] own-ship positions relative to the target then."""
    sin_c, cos_c = math.sin(target.course), math.cos(target.course)
    de = positions[:, 0] - (target.east + target.speed * sin_c * times)
    dn = positions[:, 1] - (target.north + target.speed * cos_c * times)
    return np.column_stack([de * sin_c + dn * cos_c, de * cos_c - dn * sin_c])


def zone_ellipse(target: Target) -> shapely.Polygon:
    """The target's comfort zone in its own frame [ahead, starboard]."""
    a, b = 0.5 * ZONE_LENGTH_PER_L * target.length, 0.5 * ZONE_WIDTH_PER_L * target.length
    phi = np.linspace(0.0, 2.0 * math.pi, ZONE_VERTICES, endpoint=False)
    return shapely.Polygon(np.column_stack([a * np.cos(phi), b * np.sin(phi)]))


def zone_clearance(body: np.ndarray, target: Target, exact_within_m: float) -> np.ndarray:
    """Signed distance [m] of own-ship positions in the target's frame from its comfort zone (< 0
    inside): exact within `exact_within_m` of the zone's circumscribing circle, beyond it the lower
    bound |p| - a (which is then more than `exact_within_m`)."""
    zone = zone_ellipse(target)
    a = 0.5 * ZONE_LENGTH_PER_L * target.length
    clearance = np.hypot(body[:, 0], body[:, 1]) - a  # the zone lies within the circle of radius a
    near = np.flatnonzero(clearance < exact_within_m)
    distance = shapely.distance(zone.exterior, shapely.points(body[near]))
    clearance[near] = np.where(shapely.contains_xy(zone, body[near, 0], body[near, 1]), -distance, distance)
    return clearance


def sign_changes(values: np.ndarray) -> np.ndarray:
    """Indices i where values[i] and values[i + 1] differ in sign (or one is 0)."""
    return np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) <= 0.0)


def side_breach(body: np.ndarray, duty: Obligation, rules: RuleParameters) -> tuple[int, str] | None:
    """The first sample where the own ship passes on the wrong side, and the rule; None if none."""
    ahead, starboard = body[:, 0], body[:, 1]
    if duty == Obligation.HEAD_ON:  # abeam of her: the own ship on her port side
        for i in sign_changes(ahead):
            if 0.5 * (starboard[i] + starboard[i + 1]) >= 0.0:
                return i, "head-on: passes her on her starboard side (must be port to port)"
    if duty in (Obligation.GIVE_WAY, Obligation.KEEP_OUT_OF_WAY):  # across her track: not close ahead
        for i in sign_changes(starboard):
            if 0.0 <= 0.5 * (ahead[i] + ahead[i + 1]) <= rules.crossing_ahead_m:
                return (
                    i,
                    f"crosses less than {rules.crossing_ahead_m:.0f} m ahead of her (must pass astern or farther ahead)",
                )
    return None
