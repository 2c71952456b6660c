"""Which motions the own ship may sail: the swept track in safe water, clear of the targets, on the right side.

A motion is a curve of `steering` (turns of the own ship's turning radius joined by a straight),
sampled as a polyline whose chords lie at most `chord_error_m` inside the true arcs. It is valid when

- the polyline, grown by the lateral margin (half the beam plus the cross-track allowance of the track
  controller) plus the chord error, lies inside the navigable area: exactly, as `shapely.covers` of the
  polyline by the area eroded by that distance, never a test of points along it;
- no chord, sailed at the own ship's constant speed from the motion's start time, enters a target's
  comfort zone grown by the swept hull (the lateral margin plus the chord error, and any domain margin
  the planner adds; closed form per chord, see encounter/target_domain.py) or breaks a passing-side rule;
- the first alteration from the own ship's course (the first turn of a motion that starts on the own
  ship's track ahead, on its position's ray and its course) is to starboard when the rules ask for it,
  and, when `min_alteration_rad` is set, at least that and held on for ALTERATION_HOLD_S (rule 8(b):
  readily apparent; a jog turned back at once is not).

Nothing here knows the tree: the search hands in motions and start times and gets booleans back.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely

from garrt_enc.area.navigable_area import NavigableArea
from garrt_planner.encounter.colregs import SideRule
from garrt_planner.encounter.kinematics import OwnShip, TargetSet, Vessel, wrap_angle
from garrt_planner.encounter.target_domain import grown_semi_axes, semi_axes_of
from garrt_planner.search.curve_kernels import chords_clear
from garrt_planner.search.steering import Curves, turn_straight_turn, turn_then_straight

CHORD_ERROR_M = 1.0  # the turns' polylines lie at most this far inside the true arcs
# A ship whose yaw rate lags its rudder by the Nomoto time constant T cannot follow the jump in
# curvature where a straight meets an arc of radius R: even with the turn started U T early (as
# garrt_ais_sim's track controller does) it strays about (U T)^2 / R from the track: 0.6-1.2 times
# that in closed-loop runs of 50-300 m ships at R = 2-4 L, the largest in turns of over 90 degrees.
CROSS_TRACK_LAG_FACTOR = 1.25
MIN_CROSS_TRACK_ALLOWANCE_M = 10.0  # straights and gentle turns: a track controller's steady error
# A state lies on the own ship's track ahead (unaltered) within these; a turn below TURN_TOLERANCE_RAD
# is no alteration (rounding of the steering).
ON_TRACK_TOLERANCE_M = 1.0
TURN_TOLERANCE_RAD = 1e-3
# A course within this of the own course is no alteration yet (one a radar observer would not see):
# the first alteration to starboard must be the first turn beyond it, so a jog of a degree to
# starboard does not open the way to port.
UNSEEN_ALTERATION_RAD = np.radians(5.0)
ALTERATION_HOLD_S = 60.0  # a readily apparent alteration is held this long: a radar plot shows it


def default_cross_track_allowance(own: OwnShip) -> float:
    """How far the ship may stray from its planned track: CROSS_TRACK_LAG_FACTOR (U T)^2 / R, at least
    MIN_CROSS_TRACK_ALLOWANCE_M."""
    if own.turning_radius <= 0.0:
        return MIN_CROSS_TRACK_ALLOWANCE_M
    lag = own.speed * own.yaw_time_constant
    return max(MIN_CROSS_TRACK_ALLOWANCE_M, CROSS_TRACK_LAG_FACTOR * lag * lag / own.turning_radius)


def lateral_margin(own: OwnShip, cross_track_allowance_m: float | None = None) -> float:
    """How far the track keeps from unsafe water: half the beam plus the cross-track allowance (None:
    default_cross_track_allowance)."""
    if cross_track_allowance_m is None:
        cross_track_allowance_m = default_cross_track_allowance(own)
    return 0.5 * own.beam + cross_track_allowance_m


class Motions:
    """k curves and their polylines (made when first needed): points (k, m, 2), each within
    `chord_error_m` inside the true arcs, and the arc length at each point (k, m)."""

    __slots__ = ("curves", "chord_error_m", "length", "_polylines")

    def __init__(self, curves: Curves, chord_error_m: float) -> None:
        self.curves, self.chord_error_m, self.length = curves, chord_error_m, curves.length
        self._polylines: tuple[np.ndarray, np.ndarray] | None = None

    def __len__(self) -> int:
        return len(self.curves)

    def _made(self) -> tuple[np.ndarray, np.ndarray]:
        if self._polylines is None:
            self._polylines = self.curves.points(self.chord_error_m)
        return self._polylines

    @property
    def points(self) -> np.ndarray:
        return self._made()[0]

    @property
    def arc_length(self) -> np.ndarray:
        return self._made()[1]

    def select(self, index: np.ndarray) -> Motions:
        return Motions(self.curves.select(index), self.chord_error_m)

    def chords(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Every chord of every motion: starts, ends (k (m - 1), 2) and their arc lengths s0, s1."""
        p, s = self.points, self.arc_length
        return (
            p[:, :-1].reshape(-1, 2),
            p[:, 1:].reshape(-1, 2),
            s[:, :-1].reshape(-1),
            s[:, 1:].reshape(-1),
        )


@dataclass(frozen=True)
class ShipMotion:
    """How the own ship moves between states: curves of its turning radius, sampled into polylines."""

    turning_radius: float
    chord_error_m: float = CHORD_ERROR_M

    def sampled(self, curves: Curves) -> Motions:
        return Motions(curves, self.chord_error_m)

    def to_points(self, starts: np.ndarray, courses: np.ndarray, points: np.ndarray) -> Motions:
        """From states (starts, courses) to points, arriving on whatever course the turn gives."""
        return self.sampled(turn_then_straight(starts, courses, points, self.turning_radius))

    def to_states(
        self, starts: np.ndarray, courses: np.ndarray, points: np.ndarray, end_courses: np.ndarray
    ) -> Motions:
        """From states to states: arriving on the given courses."""
        return self.sampled(turn_straight_turn(starts, courses, points, end_courses, self.turning_radius))


@dataclass
class MotionValidator:
    """The constraints of one planning problem on the own ship's motions."""

    area: NavigableArea
    own_ship: OwnShip
    targets: list[Vessel] = field(default_factory=list)  # every target's comfort zone is kept clear
    side_rules: list[SideRule] = field(default_factory=list)  # passing sides of give-way targets
    cross_track_allowance_m: float | None = None  # None: default_cross_track_allowance(own_ship)
    # how far beyond each bare comfort zone the track keeps (one for all, or one per target; see
    # target_domain.grown_semi_axes); None: the swept hull, water_margin_m
    zone_growth_m: float | np.ndarray | None = None
    # the same for a motion that starts inside a grown zone, until it is out (None: zone_growth_m)
    band_growth_m: float | np.ndarray | None = None
    starboard_first: bool = False  # the first alteration from the own course must be to starboard
    # ... while the ship is this far along its track at most (past the encounters, a turn to port is
    # the way back, not a first alteration)
    first_alteration_range_m: float = math.inf
    min_alteration_rad: float = 0.0  # a first alteration from the own course turns at least this
    # every comfort zone holds at least the circle of this radius (one for all, or one per target): the
    # passing distance a master prefers (the planner relaxes it where the water does not allow it)
    preferred_cpa_m: float | np.ndarray = 0.0

    def __post_init__(self) -> None:
        if self.cross_track_allowance_m is None:
            self.cross_track_allowance_m = default_cross_track_allowance(self.own_ship)
        self.motion = ShipMotion(self.own_ship.turning_radius)
        self.target_set = TargetSet(self.targets)
        self.set_zone_growth(
            self.water_margin_m if self.zone_growth_m is None else self.zone_growth_m, self.band_growth_m
        )
        self.time_dependent = bool(self.targets)
        self.water = self.area.eroded(self.water_margin_m)
        self._rules = np.array([rule.forbidden_band() for rule in self.side_rules], float).reshape(-1, 4)

    def set_zone_growth(self, growth_m: float | np.ndarray, band_m: float | np.ndarray | None = None) -> None:
        """Grow the comfort zones to hold every point within `growth_m` (one for all, or one per target)
        of the bare zones; a motion that starts inside one is held to the zone grown by `band_m`
        (default: the same) until it is out."""
        self.zone_growth_m, self.band_growth_m = growth_m, band_m
        bare, at_least = semi_axes_of(self.target_set), np.reshape(self.preferred_cpa_m, (-1, 1))
        self.semi_axes = np.maximum(grown_semi_axes(bare, growth_m), at_least)
        inner = self.semi_axes if band_m is None else grown_semi_axes(bare, band_m)
        self._zones = np.ascontiguousarray(np.hstack([self.semi_axes, inner]).reshape(len(bare), 4))

    @property
    def lateral_margin_m(self) -> float:
        """How far the track keeps from unsafe water: half the beam plus the cross-track allowance."""
        return lateral_margin(self.own_ship, self.cross_track_allowance_m)

    @property
    def water_margin_m(self) -> float:
        """How far the polylines of the motions keep from unsafe water: the lateral margin plus the
        chord error (the arcs bow out that far beyond their polylines)."""
        return self.lateral_margin_m + self.motion.chord_error_m

    @property
    def speed(self) -> float:
        return self.own_ship.speed

    def point_clear(self, east: float, north: float) -> bool:
        """Whether a point lies in the water left at the lateral margin."""
        return bool(shapely.intersects_xy(self.water, east, north))

    def in_water(self, motions: Motions) -> np.ndarray:
        """True for each motion whose swept track lies in safe water at the lateral margin."""
        if not len(motions):
            return np.zeros(0, bool)
        return shapely.covers(self.water, shapely.linestrings(motions.points))

    def first_alteration_refused(self, curves: Curves) -> np.ndarray:
        """True for each curve that starts unaltered (on the own ship's track ahead, on its course) and
        whose first turn is less than min_alteration_rad or not followed by ALTERATION_HOLD_S of straight
        when that is set; and, when starboard_first, each curve whose first seen alteration is to port."""
        own = self.own_ship
        ahead = np.array([np.sin(own.course), np.cos(own.course)])
        offset = curves.start - own.position
        along, across = offset @ ahead, offset @ np.array([ahead[1], -ahead[0]])
        refused = np.zeros(len(curves), bool)
        if self.starboard_first:
            refused |= self._first_seen_alteration_to_port(curves, along, across)
        if self.min_alteration_rad > 0.0:
            unaltered = (
                (along >= -ON_TRACK_TOLERANCE_M)
                & (np.abs(across) <= ON_TRACK_TOLERANCE_M)
                & (np.abs(wrap_angle(curves.course - own.course)) <= TURN_TOLERANCE_RAD)
            )
            turns_first = curves.turn1 > TURN_TOLERANCE_RAD
            first_turn = np.where(turns_first, curves.turn1, curves.turn2)
            held = turns_first & (curves.straight >= ALTERATION_HOLD_S * own.speed)
            small = (first_turn < self.min_alteration_rad) | ~held
            refused |= unaltered & (first_turn > TURN_TOLERANCE_RAD) & small
        return refused

    def _first_seen_alteration_to_port(
        self, curves: Curves, along: np.ndarray, across: np.ndarray
    ) -> np.ndarray:
        """True for each curve that starts before any seen alteration (its course within
        UNSEEN_ALTERATION_RAD of the own course, in the cone of that half-angle around the own track
        ahead) and whose turns first take the course beyond that angle to port."""
        spread = np.tan(UNSEEN_ALTERATION_RAD) * np.maximum(along, 0.0) + ON_TRACK_TOLERANCE_M
        start = wrap_angle(curves.course - self.own_ship.course)
        unseen = (
            (along >= -ON_TRACK_TOLERANCE_M)
            & (along <= self.first_alteration_range_m)
            & (np.abs(across) <= spread)
            & (np.abs(start) <= UNSEEN_ALTERATION_RAD)
        )
        after_first = start + curves.side1 * curves.turn1
        after_second = after_first + curves.side2 * curves.turn2
        first_seen = np.where(np.abs(after_first) > UNSEEN_ALTERATION_RAD, after_first, after_second)
        return unseen & (first_seen < -UNSEEN_ALTERATION_RAD)

    def clear_of_targets(self, motions: Motions, t0: np.ndarray) -> np.ndarray:
        """True for each motion, sailed from time t0, that enters no comfort zone and breaks no side rule."""
        k = len(motions)
        if not self.time_dependent or not k:
            return np.ones(k, bool)
        starts, ends, s0, s1 = motions.chords()
        per_motion = motions.points.shape[1] - 1
        start_times = np.repeat(t0, per_motion)
        targets = self.target_set
        return chords_clear(np.ascontiguousarray(starts), np.ascontiguousarray(ends), start_times + s0 / self.speed,
                            start_times + s1 / self.speed, targets.position, targets.velocity,
                            np.ascontiguousarray(targets.basis), self._zones, self._rules, per_motion)  # fmt: skip

    def valid(self, motions: Motions, t0: np.ndarray) -> np.ndarray:
        """Water and targets together for motions sailed from times t0 (one per motion); the target
        test only for motions in water."""
        finite = np.isfinite(motions.length)
        if not finite.all():
            ok = finite
            ok[finite] = self.valid(motions.select(np.flatnonzero(finite)), t0[finite])
            return ok
        ok = self.in_water(motions)
        if self.starboard_first or self.min_alteration_rad > 0.0:
            ok &= ~self.first_alteration_refused(motions.curves)
        if self.time_dependent and ok.any():
            if ok.all():
                return self.clear_of_targets(motions, t0)
            sel = np.flatnonzero(ok)
            ok[sel] = self.clear_of_targets(motions.select(sel), t0[sel])
        return ok

    def track_in_water(self, curves: Curves) -> bool:
        """A whole track in safe water at the lateral margin (targets not looked at)."""
        return bool(self.in_water(self.motion.sampled(curves)).all()) and bool(
            np.isfinite(curves.length).all()
        )

    def track_valid(self, curves: Curves) -> bool:
        """A whole track (consecutive curves from the own ship's state at t = 0) in water and clear."""
        motions = self.motion.sampled(curves)
        t0 = np.concatenate([[0.0], np.cumsum(curves.length)[:-1]]) / self.speed
        return bool(self.valid(motions, np.asarray(t0, float)).all())
