"""One planning problem and its answer: the own ship, the water, the goal and the targets; the
planner's parameters and their defaults; the result and its status (the garrt_msgs/WaypointSequence
constants); and the checks that a problem can be planned as given."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from garrt_enc.area.navigable_area import NavigableArea
from garrt_planner.encounter.colregs import (
    Assessment,
    ColregsParameters,
    Encounter,
)
from garrt_planner.encounter.kinematics import OwnShip, Vessel
from garrt_planner.planning.waypoints import Waypoint
from garrt_planner.search.motion_validator import lateral_margin
from garrt_planner.search.objective import DensityField
from garrt_planner.search.samplers import SAMPLERS
from garrt_planner.search.search_types import SearchParameters, SearchResult
from garrt_planner.search.steering import Curves


class Status(IntEnum):
    """garrt_msgs/WaypointSequence status constants."""

    SUCCESS = 0
    NO_RISK = 1
    NO_PATH = 2
    START_NOT_NAVIGABLE = 3
    GOAL_NOT_NAVIGABLE = 4
    NO_CHART = 5
    TIMEOUT = 6
    INVALID_INPUT = 7
    STAND_ON = 8
    CANCELED = 9


CHARTED_DEPTHS_ONLY = "by the charted depths alone"  # how a plan out of too shallow water begins its message
# A track controller does not sail its track exactly: plans keep this much more than the comfort zone.
DEFAULT_DOMAIN_MARGIN_M = 50.0
# The passing distance a master wants in open water, beyond the comfort zone: 0.5 nmi.
DEFAULT_PREFERRED_CPA_M = 926.0
# Rule 8(b): an alteration "large enough to be readily apparent to another vessel observing visually or
# by radar; a succession of small alterations should be avoided"; 30 deg is the figure commonly taught.
DEFAULT_MIN_ALTERATION_DEG = 30.0


@dataclass(frozen=True)
class PlannerParameters:
    w1: float = 1.0
    w2: float = 1.0
    search: SearchParameters = SearchParameters()
    colregs: ColregsParameters = ColregsParameters()
    sampler: str = "triangulation"  # a key of search.samplers.SAMPLERS
    shortcut: bool = True  # line-of-sight shortening of the tree path
    guide: bool = True  # sail the navigation mesh's guide paths into the tree before sampling
    density_share: float = 0.5  # of the samples drawn in proportion to F (with a density term), in [0, 1]
    domain_margin_m: float = DEFAULT_DOMAIN_MARGIN_M
    preferred_cpa_m: float = DEFAULT_PREFERRED_CPA_M  # 0: none
    min_alteration_deg: float = DEFAULT_MIN_ALTERATION_DEG  # 0: none
    # how far the track controller may stray from the planned track, kept clear besides half the beam;
    # None: from the own ship's speed, yaw time constant and turning radius (motion_validator.py)
    cross_track_allowance_m: float | None = None

    def __post_init__(self) -> None:
        if self.sampler not in SAMPLERS:
            raise ValueError(f"unknown sampler {self.sampler!r}, expected one of {sorted(SAMPLERS)}")
        if not 0.0 <= self.density_share <= 1.0:
            raise ValueError(f"density_share must be in [0, 1], got {self.density_share}")
        for name in ("domain_margin_m", "cross_track_allowance_m", "preferred_cpa_m", "min_alteration_deg"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be finite and >= 0, got {value}")


@dataclass
class PlanningProblem:
    area: NavigableArea
    own_ship: OwnShip  # position at t = 0, course, speed, length, draught, turning radius, beam
    goal: tuple[float, float]  # (east, north) m
    targets: list[Vessel] = field(default_factory=list)
    density: DensityField | None = None
    nominal_route: list[tuple[float, float]] | None = None  # (east, north) points, used for NO_RISK/STAND_ON
    plan_without_risk: bool = False  # search a route even when no target is at risk
    held_encounters: dict[int, Encounter] = field(default_factory=dict)  # by MMSI: see colregs.assess
    # The targets already assessed (one per target, in order), so a caller that decided to plan on
    # an assessment plans on that same one; None: plan() assesses them.
    assessments: list[Assessment] | None = None
    # The same chart by its charted depths alone (DRVAL1 >= draught + clearance: no squat, survey or
    # water-level term), in the area's frame: planned in when the own ship is already in water the
    # area's rule calls too shallow, to bring her out of it. None: no such fallback.
    charted_area: NavigableArea | None = None


@dataclass
class PlanResult:
    status: Status
    message: str
    assessments: list[Assessment] = field(default_factory=list)
    encounter: Encounter = Encounter.NONE  # the most urgent give-way encounter
    target_mmsi: int = 0
    waypoints: list[Waypoint] = field(default_factory=list)
    track: Curves | None = None  # the curves the own ship sails, from its state at t = 0
    turning_radius_m: float = math.nan  # of the track's turns
    lateral_margin_m: float = math.nan  # kept from unsafe water on each side of the track
    preferred_cpa_m: float = 0.0  # the passing distance from the targets the track keeps at least
    charted_depths_only: bool = False  # planned in the charted-only water (PlanningProblem.charted_area)
    tree_path: np.ndarray | None = None  # (k, 2) states of the search's path before shortening
    cost: float = math.nan
    length_m: float = math.nan
    iterations: int = 0
    planning_time_s: float = 0.0
    first_solution_s: float | None = None
    trace: list[tuple[float, float]] = field(default_factory=list)
    density_used: bool = False
    search: SearchResult | None = None

    @property
    def points(self) -> np.ndarray | None:
        """(k, 2) [east, north] of the waypoints."""
        return (
            np.array([[w.east, w.north] for w in self.waypoints]).reshape(-1, 2) if self.waypoints else None
        )

    @property
    def waypoint_rows(self) -> np.ndarray:
        """(k, 3) [north, east, acceptance radius] of the waypoints, as a track controller reads them."""
        return np.array([[w.north, w.east, w.acceptance_radius] for w in self.waypoints]).reshape(-1, 3)


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def own_ship_error(own: OwnShip) -> str | None:
    """Why the own ship's state cannot be planned from (NaN, negative speed, ...), or None."""
    if not _finite(own.east, own.north, own.course, own.speed, own.length, own.turning_radius, own.beam,
                   own.yaw_time_constant, own.latency_s):  # fmt: skip
        return "own ship state has a NaN or infinite field"
    if (
        own.speed <= 0.0
        or own.length <= 0.0
        or own.turning_radius < 0.0
        or own.beam <= 0.0
        or own.yaw_time_constant < 0.0
        or own.latency_s < 0.0
    ):
        return (
            "own ship needs speed > 0, length > 0, beam > 0, turning radius >= 0, yaw time constant >= 0, "
            f"latency >= 0 (got {own.speed}, {own.length}, {own.beam}, {own.turning_radius}, "
            f"{own.yaw_time_constant}, {own.latency_s})"
        )
    if not math.isfinite(lateral_margin(own)):
        return "own ship's beam, speed, yaw time constant and turning radius give no finite track margin"
    return None


def validate(problem: PlanningProblem) -> str | None:
    """Why the problem cannot be planned as given (NaN, negative speed, ...), or None."""
    own_error = own_ship_error(problem.own_ship)
    if own_error:
        return own_error
    if not _finite(*problem.goal):
        return "goal has a NaN or infinite coordinate"
    for t in problem.targets:
        if not _finite(t.east, t.north, t.course, t.speed, t.length) or t.speed < 0.0 or t.length <= 0.0:
            return f"target {t.mmsi} needs finite fields, speed >= 0 and length > 0"
    return None
