"""COLREGs rules 13-18: risk of collision, encounter classification, stand-on escalation and passing sides.

The own ship is taken to be a power-driven vessel under way. Sectors and thresholds (degrees, documented
defaults, all named parameters of `ColregsParameters`), applied in this order:
- Not under way: a target slower than `min_under_way_speed_m_s` (0.5 kn), or whose AIS navigational
  status says at anchor, moored or aground, is an obstacle lying still. Its course means nothing, so it
  is kept clear of (its comfort zone along its heading, or a circle when the heading is unknown) with
  no passing-side rule -> NOT_UNDER_WAY. Rules 13-15 apply only to vessels under way.
- Overtaking (rule 13) is judged from both vessels' points of view. A vessel "coming up with another
  vessel from a direction more than 22.5 degrees abaft her beam" overtakes, whatever its speed: it
  lies in the other's stern sector (relative bearing beyond 112.5 deg from the other's bow) and the
  range closes. The own ship in the target's stern sector -> OVERTAKING (give way, either side; on
  the sector's limit it is in doubt and assumes it overtakes, rule 13(c)); the target in the own
  ship's stern sector -> OVERTAKEN (the own ship stands on, rule 17). Rule 13 applies before 14,
  15 and 18 ("notwithstanding anything contained in the Rules of Part B, Sections I and II").
- Rule 18: a target whose navigational status says not under command, restricted in her ability to
  manoeuvre, constrained by her draught, engaged in fishing or under way sailing -> KEEP_OUT_OF_WAY:
  the own ship keeps out of her way whatever the geometry, and does not cross ahead of her.
- Head-on (rule 14): courses reciprocal within `reciprocal_tolerance_deg` (15) and the target
  ahead within `head_on_bearing_deg` (15) -> HEAD_ON, pass port to port. "When a vessel is in any
  doubt as to whether such a situation exists she shall assume that it does" (14(c)): within
  `doubt_band_deg` (5) more of both limits the encounter is head-on too, and "reciprocal" is judged
  against the own ship's course now and the courses of the route legs it sails before the CPA, so a
  bend in the route does not turn a meeting into a crossing. Once head-on, an encounter stays so until
  the target is past (see `assess`): verdicts do not flicker.
- Crossing (rule 15): otherwise, target on the own starboard side (relative bearing 0..180 deg, not
  overtaking) -> CROSSING_GIVE_WAY; on the port side -> CROSSING_STAND_ON.
- Rule 17 for the stand-on encounters (CROSSING_STAND_ON, OVERTAKEN): the own ship keeps course and
  speed, but keeps watching. When the target's track still leads into its comfort zone and TCPA is
  down to `stand_on_act_tcpa_s` (360 s), the give-way vessel is not taking appropriate action and the
  own ship may act (17(a)(ii)) -> STAND_ON_MAY_ACT. When TCPA is down to the last moment at which the
  own ship's manoeuvre alone still clears the zone (`last_moment_tcpa_s`: its reaction time, the plan's
  latency and yaw lag, a 90 deg turn and the time to pass the zone) it must act (17(b)) ->
  STAND_ON_MUST_ACT. Acting so, it does not alter to port for a vessel on its own port side (17(c)).
A target is at risk when 0 <= TCPA <= `tcpa_max_s` (1200 s) and DCPA <= `dcpa_max_m` (1 nmi).

Conflicting obligations: the own ship plans once for every target. When it must keep out of the way
of any target, or may act under rule 17, it plans an evasive path that keeps clear of every target's
comfort zone (stand-on targets included) and obeys the passing-side rules of all of them; a first
alteration to starboard is required when any of them asks for it (head-on, crossing give-way, rule
17(c)). Otherwise it stands on.

Passing-side rules are evaluated in the target's body frame (x ahead, y starboard), where the own
ship moves on a straight line along each edge:
- HEAD_ON: whenever the own ship crosses the target's beam line (x = 0) it is on the target's port
  side (y < 0), so both ships have the other to port: port-to-port.
- CROSSING_GIVE_WAY and KEEP_OUT_OF_WAY: the own ship never crosses the target's track line (y = 0)
  less than `crossing_ahead_limit_m` ahead of the target (0 <= x <= limit; default: nowhere ahead).
  Rule 15 says "avoid crossing ahead of the other vessel".
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from garrt_enc.units import KNOT_M_S, NAUTICAL_MILE_M
from garrt_planner.encounter.kinematics import OwnShip, Vessel, bearing, cpa_tcpa, wrap_angle
from garrt_planner.encounter.target_domain import domain_semi_axes

RULE13_ABAFT_BEAM_DEG = 112.5  # 22.5 deg abaft the beam (COLREGs rule 13(b))
# ITU-R M.1371-5 navigational status: lying still (at anchor 1, moored 5, aground 6), and the vessels a
# power-driven vessel keeps out of the way of by rule 18 (not under command 2, restricted in her ability
# to manoeuvre 3, constrained by her draught 4, engaged in fishing 7, under way sailing 8).
NAV_STATUS_NOT_UNDER_WAY = frozenset({1, 5, 6})
NAV_STATUS_KEEP_OUT_OF_WAY = frozenset({2, 3, 4, 7, 8})


class Encounter(IntEnum):
    """Encounter types; values and names are the garrt_msgs/WaypointSequence constants."""

    NONE = 0
    HEAD_ON = 1
    CROSSING_GIVE_WAY = 2
    CROSSING_STAND_ON = 3
    OVERTAKING = 4
    OVERTAKEN = 5
    NOT_UNDER_WAY = 6
    KEEP_OUT_OF_WAY = 7
    STAND_ON_MAY_ACT = 8
    STAND_ON_MUST_ACT = 9


# The own ship keeps out of the way of these targets ...
GIVE_WAY = (
    Encounter.HEAD_ON,
    Encounter.CROSSING_GIVE_WAY,
    Encounter.OVERTAKING,
    Encounter.NOT_UNDER_WAY,
    Encounter.KEEP_OUT_OF_WAY,
)
STAND_ON = (Encounter.CROSSING_STAND_ON, Encounter.OVERTAKEN)  # ... keeps course and speed for these ...
ESCALATED = (Encounter.STAND_ON_MAY_ACT, Encounter.STAND_ON_MUST_ACT)  # ... and acts for these (rule 17)
ACTS = GIVE_WAY + ESCALATED  # the encounters the own ship plans an evasive path for


@dataclass(frozen=True)
class ColregsParameters:
    overtaking_sector_deg: float = RULE13_ABAFT_BEAM_DEG  # |relative bearing| beyond this: abaft
    head_on_bearing_deg: float = 15.0  # target within this of own bow
    reciprocal_tolerance_deg: float = 15.0  # |course difference - 180| within this
    doubt_band_deg: float = 5.0  # rule 14(c): head-on assumed within this beyond both head-on limits
    crossing_ahead_limit_m: float = math.inf  # give-way: never cross the track this close ahead
    dcpa_max_m: float = NAUTICAL_MILE_M  # at risk when DCPA <= this ...
    tcpa_max_s: float = 1200.0  # ... and 0 <= TCPA <= this
    min_under_way_speed_m_s: float = 0.5 * KNOT_M_S  # slower than this: not under way (lying still)
    stand_on_act_tcpa_s: float = 360.0  # rule 17(a)(ii): the give-way vessel has not acted by this TCPA


@dataclass(frozen=True)
class Assessment:
    """One target as seen from the own ship at time 0."""

    target: Vessel  # as the planner predicts it: lying still when not under way
    encounter: Encounter  # NONE when not at risk
    dcpa_m: float
    tcpa_s: float
    at_risk: bool
    relative_bearing_rad: float = math.nan  # of the target from the own ship's bow


def relative_bearing(observer: Vessel, other: Vessel, course: float | None = None) -> float:
    """Bearing [rad, -pi..pi) of `other` from `observer`, relative to `course` (default: the observer's)."""
    course = observer.course if course is None else course
    return float(wrap_angle(bearing(observer.east, observer.north, other.east, other.north) - course))


def closing(own: Vessel, target: Vessel) -> bool:
    """True while the range between the two decreases (one is "coming up with" the other)."""
    return float((target.position - own.position) @ (target.velocity - own.velocity)) < 0.0


def not_under_way(target: Vessel, params: ColregsParameters = ColregsParameters()) -> bool:
    """A vessel lying still: too slow for its course to mean anything, or at anchor, moored or aground."""
    return target.speed < params.min_under_way_speed_m_s or target.nav_status in NAV_STATUS_NOT_UNDER_WAY


def lying_still(target: Vessel) -> Vessel:
    """A target not under way as the plan predicts it: where it is, at speed 0, its zone along its
    heading (the course field of a stopped vessel means nothing; see target_domain for no heading)."""
    course = target.heading if math.isfinite(target.heading) else target.course
    return dataclasses.replace(target, course=course, speed=0.0)


def _head_on(own: Vessel, target: Vessel, courses: Sequence[float], params: ColregsParameters) -> bool:
    """Rule 14 with 14(c): reciprocal and ahead within the limits plus the doubt band, for any of the
    own ship's courses (now and along the route before the CPA)."""
    band = params.doubt_band_deg
    ahead, reciprocal = (
        math.radians(params.head_on_bearing_deg + band),
        math.radians(params.reciprocal_tolerance_deg + band),
    )
    return any(
        abs(relative_bearing(own, target, course)) <= ahead
        and abs(float(wrap_angle(target.course - course - math.pi))) <= reciprocal
        for course in courses
    )


def classify(
    own: Vessel,
    target: Vessel,
    params: ColregsParameters = ColregsParameters(),
    courses_ahead: Sequence[float] = (),
) -> Encounter:
    """The encounter type (risk and rule 17 not considered). `courses_ahead`: the own ship's courses
    along its route before the CPA, besides its course now (rule 14(c))."""
    if not_under_way(target, params):
        return Encounter.NOT_UNDER_WAY
    abaft = math.radians(params.overtaking_sector_deg)
    bearing_of_target = relative_bearing(own, target)
    if closing(own, target):
        if abs(relative_bearing(target, own)) >= abaft:
            return Encounter.OVERTAKING
        if abs(bearing_of_target) > abaft:
            return Encounter.OVERTAKEN
    if target.nav_status in NAV_STATUS_KEEP_OUT_OF_WAY:
        return Encounter.KEEP_OUT_OF_WAY
    if _head_on(own, target, [own.course, *courses_ahead], params):
        return Encounter.HEAD_ON
    return Encounter.CROSSING_GIVE_WAY if bearing_of_target >= 0.0 else Encounter.CROSSING_STAND_ON


def track_enters_zone(own: Vessel, target: Vessel, horizon_s: float) -> bool:
    """Whether the own ship, both on constant velocities for `horizon_s`, enters the target's comfort
    zone (the closest point of the relative line to the zone's centre, scaled by its semi-axes)."""
    semi = np.array(domain_semi_axes(target))
    ahead = np.array([math.sin(target.course), math.cos(target.course)])
    basis = np.column_stack([ahead, [ahead[1], -ahead[0]]])  # world -> [ahead, starboard]
    a = ((own.position - target.position) @ basis) / semi
    b = (horizon_s * (own.velocity - target.velocity) @ basis) / semi
    bb = float(b @ b)
    s = 0.0 if bb == 0.0 else float(np.clip(-(a @ b) / bb, 0.0, 1.0))
    closest = a + s * b
    return float(closest @ closest) < 1.0


def last_moment_tcpa_s(own: Vessel, target: Vessel) -> float:
    """Rule 17(b): the TCPA below which the own ship's manoeuvre alone no longer clears the target's
    zone: its reaction time, a 90 deg turn at its turning radius, and the time the relative motion
    takes to pass the zone's length."""
    if not isinstance(own, OwnShip) or own.speed <= 0.0:
        return 0.0
    quarter_turn_s = 0.5 * math.pi * own.turning_radius / own.speed
    closing_speed = float(np.linalg.norm(target.velocity - own.velocity))
    zone_s = 2.0 * domain_semi_axes(target)[0] / closing_speed if closing_speed > 0.0 else 0.0
    return own.reaction_time_s + quarter_turn_s + zone_s


def _rule_17(own: Vessel, target: Vessel, tcpa: float, params: ColregsParameters) -> Encounter | None:
    """The escalation of a stand-on encounter whose give-way vessel is not keeping out of the way."""
    if not track_enters_zone(own, target, max(tcpa, 0.0) * 2.0):
        return None
    if tcpa <= last_moment_tcpa_s(own, target):
        return Encounter.STAND_ON_MUST_ACT
    return Encounter.STAND_ON_MAY_ACT if tcpa <= params.stand_on_act_tcpa_s else None


def _kept(fresh: Encounter, held: Encounter | None, tcpa: float) -> Encounter:
    """The encounter to go on with: a fresh give-way verdict, the later stage of a rule-17 escalation,
    or else the one held until the target is past (see `assess`)."""
    if held is None or tcpa < 0.0 or fresh in GIVE_WAY:
        return fresh
    if fresh in ESCALATED and held in ESCALATED:
        return max(fresh, held)
    return held


def assess(
    own: Vessel,
    targets: list[Vessel],
    params: ColregsParameters = ColregsParameters(),
    held: Mapping[int, Encounter] | None = None,
    courses_ahead: Sequence[float] = (),
) -> list[Assessment]:
    """CPA/TCPA, risk and encounter type of every target (targets not under way lying still).

    `held`: the encounters the own ship acted on earlier, by MMSI. Until such a target is past the
    closest point (TCPA < 0) the own ship goes on keeping out of its way, whatever its evasive course
    makes of the target now: it keeps out of the way "until the other vessel is finally past and
    clear" (rule 8(d)). Without this, altering to starboard in a head-on makes the target look like a
    crossing from port, and standing on would steer the own ship back towards it. A fresh give-way
    classification (say the target turned) replaces the held one.
    `courses_ahead`: the own ship's courses along its route (rule 14(c), see `classify`).
    """
    held = held or {}
    out = []
    for target in targets:
        if not_under_way(target, params):
            target = lying_still(target)
        dcpa, tcpa = cpa_tcpa(own, target)
        at_risk = 0.0 <= tcpa <= params.tcpa_max_s and dcpa <= params.dcpa_max_m
        encounter = classify(own, target, params, courses_ahead) if at_risk else Encounter.NONE
        if encounter in STAND_ON:
            encounter = _rule_17(own, target, tcpa, params) or encounter
        if target.mmsi in held:
            kept = _kept(encounter, held[target.mmsi], tcpa)
            at_risk = at_risk or kept != encounter
            encounter = kept
        out.append(Assessment(target, encounter, dcpa, tcpa, at_risk, relative_bearing(own, target)))
    return out


def held_encounters(assessments: list[Assessment]) -> dict[int, Encounter]:
    """The encounters to hold after this assessment (made with the earlier ones held): those the own
    ship acts on; passed targets (TCPA < 0) and vanished ones drop out."""
    return {a.target.mmsi: a.encounter for a in assessments if a.encounter in ACTS and a.tcpa_s >= 0.0}


def acted_on(assessments: list[Assessment]) -> list[Assessment]:
    """The targets the own ship acts on (gives way to, or acts for under rule 17), most urgent first."""
    return sorted((a for a in assessments if a.encounter in ACTS), key=lambda a: a.tcpa_s)


def starboard_first(assessments: list[Assessment]) -> bool:
    """Whether the own ship's first alteration must be to starboard: it gives way in a head-on or
    crossing encounter, or acts under rule 17 for a vessel on its own port side (17(c))."""
    return any(
        a.encounter in (Encounter.HEAD_ON, Encounter.CROSSING_GIVE_WAY)
        or (a.encounter in ESCALATED and a.relative_bearing_rad < 0.0)
        for a in assessments
    )


@dataclass(frozen=True)
class SideRule:
    """Where the own ship may not cross one of a target's body axes.

    At a crossing of the line `crossing_axis` = 0 the other body coordinate must lie outside
    [forbidden_from, forbidden_to] (metres; the ends belong to the forbidden part).
    """

    target_index: int  # into the problem's target list
    crossing_axis: int  # 0: the target's beam line (x = 0), 1: its track line (y = 0)
    forbidden_from: float
    forbidden_to: float

    def forbidden_band(self) -> tuple[float, float, float, float]:
        """(target index, axis crossed, forbidden from, to) of the other body coordinate at a crossing."""
        return (float(self.target_index), float(self.crossing_axis), self.forbidden_from, self.forbidden_to)

    def violated(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """True for each edge r(s) = A + s B (body frame, (k, 2)) crossing the line in the forbidden part."""
        k, other = self.crossing_axis, 1 - self.crossing_axis
        moving = b[:, k] != 0.0
        s = np.where(moving, -a[:, k] / np.where(moving, b[:, k], 1.0), -1.0)
        crosses = moving & (s >= 0.0) & (s <= 1.0)
        at = a[:, other] + s * b[:, other]
        return crosses & (at >= self.forbidden_from) & (at <= self.forbidden_to)


def side_rules(
    assessments: list[Assessment], params: ColregsParameters = ColregsParameters()
) -> list[SideRule]:
    """The passing-side constraints of the give-way encounters (indices follow `assessments`)."""
    rules = []
    for i, a in enumerate(assessments):
        if a.encounter == Encounter.HEAD_ON:  # abeam of the target only on its port side
            rules.append(SideRule(i, crossing_axis=0, forbidden_from=0.0, forbidden_to=math.inf))
        elif a.encounter in (Encounter.CROSSING_GIVE_WAY, Encounter.KEEP_OUT_OF_WAY):  # not ahead of it
            rules.append(
                SideRule(i, crossing_axis=1, forbidden_from=0.0, forbidden_to=params.crossing_ahead_limit_m)
            )
    return rules


def starboard_preferred(assessments: list[Assessment]) -> list[SideRule] | None:
    """The passing a master prefers where the rules leave the side free, or None where they do not:
    the own ship overtakes (rule 13) or keeps out of the way of a vessel under way (rule 18). Then its
    first seen alteration is to starboard, and it passes each overtaken vessel on her starboard side
    (the side rules returned; indices follow `assessments`): the habit of the sea, not a rule, so it is
    asked first and dropped where the water does not allow it. A vessel of rule 18 crossing from port
    too: turning to port towards her, for her stern, took the own ship into her zone."""
    if not any(a.encounter in (Encounter.OVERTAKING, Encounter.KEEP_OUT_OF_WAY) for a in assessments):
        return None
    return [  # abeam of her only on her starboard side
        SideRule(i, crossing_axis=0, forbidden_from=-math.inf, forbidden_to=0.0)
        for i, a in enumerate(assessments)
        if a.encounter == Encounter.OVERTAKING
    ]
