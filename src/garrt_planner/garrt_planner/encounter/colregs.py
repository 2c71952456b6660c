"""COLREGs rules 13-15: risk of collision, encounter classification and the passing-side rules.

Sectors (degrees, documented defaults, all named parameters of `ColregsParameters`):
- Overtaking (rule 13) is judged from both vessels' points of view. A vessel "coming up with another
  vessel from a direction more than 22.5 degrees abaft her beam" overtakes, whatever its speed: it
  lies in the other's stern sector (relative bearing beyond 112.5 deg from the other's bow) and the
  range closes. The own ship in the target's stern sector -> OVERTAKING (give way, either side; on
  the sector's limit it is in doubt and assumes it overtakes, rule 13(c)); the target in the own
  ship's stern sector -> OVERTAKEN (the own ship stands on, rule 17). Rule 13 applies before 14 and
  15 ("notwithstanding anything contained in the Rules of Part B, Sections I and II").
- Head-on (rule 14): courses reciprocal within `reciprocal_tolerance_deg` (15) and the target
  ahead within `head_on_bearing_deg` (15) -> HEAD_ON, pass port to port.
- Crossing (rule 15): otherwise, target on the own starboard side (relative bearing 0..180 deg, not
  overtaking) -> CROSSING_GIVE_WAY; on the port side -> CROSSING_STAND_ON.
A target is at risk when 0 <= TCPA <= `tcpa_max_s` (1200 s) and DCPA <= `dcpa_max_m` (1 nmi).

Passing-side rules are evaluated in the target's body frame (x ahead, y starboard), where the own
ship moves on a straight line along each edge:
- HEAD_ON: whenever the own ship crosses the target's beam line (x = 0) it is on the target's port
  side (y < 0), so both ships have the other to port: port-to-port.
- CROSSING_GIVE_WAY: the own ship never crosses the target's track line (y = 0) less than
  `crossing_ahead_limit_m` ahead of the target (0 <= x <= limit). Rule 15 says "avoid crossing
  ahead of the other vessel"; a crossing farther ahead than the limit is no close-quarters
  situation (see the package README for the default).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from garrt_planner.encounter.kinematics import Vessel, bearing, cpa_tcpa, wrap_angle

RULE13_ABAFT_BEAM_DEG = 112.5  # 22.5 deg abaft the beam (COLREGs rule 13(b))
NAUTICAL_MILE_M = 1852.0


class Encounter(IntEnum):
    """Encounter types; values and names are the garrt_msgs/WaypointSequence constants."""

    NONE = 0
    HEAD_ON = 1
    CROSSING_GIVE_WAY = 2
    CROSSING_STAND_ON = 3
    OVERTAKING = 4
    OVERTAKEN = 5


GIVE_WAY = (Encounter.HEAD_ON, Encounter.CROSSING_GIVE_WAY, Encounter.OVERTAKING)
STAND_ON = (Encounter.CROSSING_STAND_ON, Encounter.OVERTAKEN)


@dataclass(frozen=True)
class ColregsParameters:
    overtaking_sector_deg: float = RULE13_ABAFT_BEAM_DEG  # |relative bearing| beyond this: abaft
    head_on_bearing_deg: float = 15.0  # target within this of own bow
    reciprocal_tolerance_deg: float = 15.0  # |course difference - 180| within this
    crossing_ahead_limit_m: float = NAUTICAL_MILE_M  # give-way: never cross the track this close ahead
    dcpa_max_m: float = NAUTICAL_MILE_M  # at risk when DCPA <= this ...
    tcpa_max_s: float = 1200.0  # ... and 0 <= TCPA <= this


@dataclass(frozen=True)
class Assessment:
    """One target as seen from the own ship at time 0."""

    target: Vessel
    encounter: Encounter  # NONE when not at risk
    dcpa_m: float
    tcpa_s: float
    at_risk: bool


def relative_bearing(observer: Vessel, other: Vessel) -> float:
    """Bearing [rad, -pi..pi) of `other` from `observer`, relative to the observer's course."""
    return float(
        wrap_angle(bearing(observer.east, observer.north, other.east, other.north) - observer.course)
    )


def closing(own: Vessel, target: Vessel) -> bool:
    """True while the range between the two decreases (one is "coming up with" the other)."""
    return float((target.position - own.position) @ (target.velocity - own.velocity)) < 0.0


def classify(own: Vessel, target: Vessel, params: ColregsParameters = ColregsParameters()) -> Encounter:
    """The encounter type by relative bearings, closing and course difference (risk not considered)."""
    abaft = math.radians(params.overtaking_sector_deg)
    bearing_of_target = relative_bearing(own, target)
    if closing(own, target):
        if abs(relative_bearing(target, own)) >= abaft:
            return Encounter.OVERTAKING
        if abs(bearing_of_target) > abaft:
            return Encounter.OVERTAKEN
    reciprocal = abs(float(wrap_angle(target.course - own.course - math.pi)))
    if abs(bearing_of_target) <= math.radians(params.head_on_bearing_deg) and reciprocal <= math.radians(
        params.reciprocal_tolerance_deg
    ):
        return Encounter.HEAD_ON
    return Encounter.CROSSING_GIVE_WAY if bearing_of_target >= 0.0 else Encounter.CROSSING_STAND_ON


def assess(
    own: Vessel,
    targets: list[Vessel],
    params: ColregsParameters = ColregsParameters(),
    held: Mapping[int, Encounter] | None = None,
) -> list[Assessment]:
    """CPA/TCPA, risk and encounter type of every target.

    `held`: give-way encounters found earlier, by MMSI. Until such a target is past the closest
    point (TCPA < 0) the own ship stays the give-way vessel, whatever its evasive course makes of the
    target now: it keeps out of the way "until the other vessel is finally past and clear" (rule
    8(d)). Without this, altering to starboard in a head-on makes the target look like a crossing
    from port, and standing on would steer the own ship back towards it. A fresh give-way
    classification (say the target turned) replaces the held one.
    """
    held = held or {}
    out = []
    for target in targets:
        dcpa, tcpa = cpa_tcpa(own, target)
        at_risk = 0.0 <= tcpa <= params.tcpa_max_s and dcpa <= params.dcpa_max_m
        encounter = classify(own, target, params) if at_risk else Encounter.NONE
        if target.mmsi in held and tcpa >= 0.0 and encounter not in GIVE_WAY:
            encounter, at_risk = held[target.mmsi], True
        out.append(Assessment(target, encounter, dcpa, tcpa, at_risk))
    return out


def held_encounters(assessments: list[Assessment]) -> dict[int, Encounter]:
    """The give-way encounters to hold after this assessment (made with the earlier ones held):
    passed targets (TCPA < 0) and vanished ones drop out."""
    return {a.target.mmsi: a.encounter for a in assessments if a.encounter in GIVE_WAY and a.tcpa_s >= 0.0}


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
        elif a.encounter == Encounter.CROSSING_GIVE_WAY:  # not across its track close ahead of it
            rules.append(
                SideRule(i, crossing_axis=1, forbidden_from=0.0, forbidden_to=params.crossing_ahead_limit_m)
            )
    return rules
