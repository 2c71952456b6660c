"""The ship's motions: turn-straight(-turn) curves of the turning radius, and their check against the water.

Expected figures come from plane geometry done here (circle through the start, tangent lines), not
from the planner's formulas."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from planner_fixtures import FRAME

from garrt_enc.area.navigable_area import NavigableArea
from garrt_planner.encounter.kinematics import OwnShip, Vessel
from garrt_planner.search.motion_validator import CHORD_ERROR_M, MotionValidator, ShipMotion
from garrt_planner.search.steering import Curves

RADIUS = 300.0


def _headings(points: np.ndarray) -> np.ndarray:
    d = np.diff(points, axis=0)
    return np.arctan2(d[:, 0], d[:, 1])


def test_a_turn_then_straight_starts_on_the_course_and_turns_no_tighter_than_the_radius():
    rng = np.random.default_rng(4)
    starts, courses = rng.uniform(-500, 500, (200, 2)), rng.uniform(-math.pi, math.pi, 200)
    targets = starts + rng.uniform(-3000, 3000, (200, 2))
    motions = ShipMotion(RADIUS, chord_error_m=0.05).to_points(starts, courses, targets)
    ok = np.isfinite(motions.length)
    assert ok.mean() > 0.9
    for p, c, t in zip(motions.points[ok], courses[ok], targets[ok], strict=True):
        p = p[np.concatenate([[True], np.hypot(*np.diff(p, axis=0).T) > 1e-9])]
        assert np.allclose(p[-1], t, atol=1e-6)  # it ends at the target
        heading = _headings(p)
        first = (heading[0] - c + math.pi) % (2 * math.pi) - math.pi
        assert abs(first) < 0.06  # leaves on the ship's course (the first chord of a 0.05 m sagitta)
        # the curvature between successive chords never exceeds 1 / R: turn angle / chord length
        turn = np.abs((np.diff(heading) + math.pi) % (2 * math.pi) - math.pi)
        chords = np.hypot(*np.diff(p, axis=0).T)
        mid = 0.5 * (chords[1:] + chords[:-1])
        assert np.all(turn <= mid / RADIUS * 1.001 + 1e-9)


def test_a_turn_straight_turn_arrives_on_the_given_course():
    rng = np.random.default_rng(5)
    starts, courses = rng.uniform(-500, 500, (100, 2)), rng.uniform(-math.pi, math.pi, 100)
    targets, end_courses = rng.uniform(-3000, 3000, (100, 2)), rng.uniform(-math.pi, math.pi, 100)
    motions = ShipMotion(RADIUS, chord_error_m=0.05).to_states(starts, courses, targets, end_courses)
    for p, t, c in zip(motions.points, targets, end_courses, strict=True):
        p = p[np.concatenate([[True], np.hypot(*np.diff(p, axis=0).T) > 1e-9])]
        assert np.allclose(p[-1], t, atol=1e-6)
        last = (_headings(p)[-1] - c + math.pi) % (2 * math.pi) - math.pi
        assert abs(last) < 0.06


def test_the_turn_is_checked_where_it_bows_out_not_only_along_its_chord():
    """Heading east 50 m from the east bank of a 400 m channel, for a point 600 m north: the port turn of
    300 m swings 300 m east of the start (the circle through the start with its centre 300 m north),
    far over the bank, while the chord from start to end stays in the channel."""
    water = NavigableArea.from_geometry(shapely.box(0.0, -1000.0, 400.0, 2000.0), FRAME, draught_m=9.0)
    own = OwnShip(350.0, 0.0, math.pi / 2, 5.0, 20.0, 0, 5.0, RADIUS, beam_m=4.0)
    validator = MotionValidator(water, own, cross_track_allowance_m=0.0)
    bow_out = validator.motion.to_points(own.position, [own.course], [[350.0, 600.0]])
    assert shapely.covers(water.geometry, shapely.LineString([own.position, [350.0, 600.0]]))  # the chord
    assert bow_out.points[0][:, 0].max() == pytest.approx(350.0 + RADIUS, abs=CHORD_ERROR_M)
    assert not validator.in_water(bow_out)[0]
    # the same motion from the middle of a channel wide enough for it is in water
    wide = NavigableArea.from_geometry(shapely.box(-400.0, -1000.0, 1000.0, 2000.0), FRAME, draught_m=9.0)
    assert MotionValidator(wide, own, cross_track_allowance_m=0.0).in_water(bow_out)[0]


def test_a_motion_is_checked_alike_alone_and_among_others():
    """A motion's polyline (and so its check) does not depend on the other motions of its batch: a
    gentle turn checked beside a sharp one gets the chords it gets alone, not the sharp turn's finer ones."""
    rng = np.random.default_rng(6)
    starts, courses = rng.uniform(0.0, 400.0, (300, 2)), rng.uniform(-math.pi, math.pi, 300)
    motions = ShipMotion(RADIUS).to_points(starts, courses, starts + rng.uniform(-1500, 1500, (300, 2)))
    water = NavigableArea.from_geometry(shapely.box(-600.0, -600.0, 1000.0, 1000.0), FRAME, draught_m=9.0)
    own = OwnShip(200.0, 200.0, 0.0, 5.0, 20.0, 0, 5.0, RADIUS, beam_m=4.0)
    validator = MotionValidator(water, own, cross_track_allowance_m=0.0)
    together = validator.valid(motions, 0.0)
    assert 0.1 < together.mean() < 0.9  # near the banks: the check decides
    for i in range(len(motions)):
        alone = motions.select(np.array([i]))
        assert np.array_equal(np.unique(alone.points[0], axis=0), np.unique(motions.points[i], axis=0))
        assert validator.valid(alone, 0.0)[0] == together[i]


def _without_repeats(points: np.ndarray) -> np.ndarray:
    """The points with exact consecutive repeats dropped (no tolerance)."""
    return points[np.concatenate([[True], np.any(np.diff(points, axis=0) != 0.0, axis=1)])]


def test_a_motion_padded_in_its_batch_repeats_its_points_exactly():
    """Turn-straight motions batched with turn-straight-turn ones get padded to the same number of
    points. The padding must repeat their end exactly, and every polyline must start exactly at its
    state: a pad point off by a rounding step is a chord that can cross a target's track line where the
    goal lies on it, so the check of a motion would change with its batch."""
    rng = np.random.default_rng(7)
    starts, courses = rng.uniform(-500, 500, (100, 2)), rng.uniform(-math.pi, math.pi, 100)
    targets, end_courses = rng.uniform(-3000, 3000, (100, 2)), rng.uniform(-math.pi, math.pi, 100)
    motion = ShipMotion(RADIUS)
    straight_on = motion.to_points(starts, courses, targets).curves
    batch = motion.sampled(
        Curves.joined([straight_on, motion.to_states(starts, courses, targets, end_courses).curves])
    )
    assert np.array_equal(batch.points[:, 0], np.concatenate([starts, starts]))
    for i in range(len(straight_on)):
        alone = motion.sampled(straight_on.select(np.array([i]))).points[0]
        assert np.array_equal(_without_repeats(batch.points[i]), _without_repeats(alone))


def test_a_target_is_checked_wherever_the_motion_can_reach_it():
    """The check skips a target only when its zone stays beyond the motion's reach. A 1.2 km straight
    north ends 300 m short of a vessel lying still 1.5 km ahead, inside her 400 m half-length; a fast
    target starting 3.2 km away meets the motion's end: both are entries, and a target that stays
    5 km off all the while is clear."""
    water = NavigableArea.from_geometry(shapely.box(-9000.0, -9000.0, 9000.0, 9000.0), FRAME, draught_m=9.0)
    own = OwnShip(0.0, 0.0, 0.0, 6.0, 100.0, 0, 5.0, RADIUS, beam_m=10.0)
    straight = ShipMotion(RADIUS).to_points(np.zeros((1, 2)), np.zeros(1), np.array([[0.0, 1200.0]]))
    meets_end = 3000.0 / (1200.0 / own.speed)  # [m/s] from 3 km east to the motion's end at its end time
    cases = {
        "lying still ahead": (Vessel(0.0, 1500.0, 0.0, 0.0, 100.0, 1), False),
        "coming to the motion's end": (Vessel(3000.0, 1200.0, 1.5 * math.pi, meets_end, 100.0, 2), False),
        "staying off": (Vessel(5000.0, 1200.0, 0.5 * math.pi, 5.0, 100.0, 3), True),
    }
    for name, (target, clear) in cases.items():
        validator = MotionValidator(water, own, [target], cross_track_allowance_m=0.0)
        assert bool(validator.clear_of_targets(straight, np.zeros(1))[0]) == clear, name
    # A loop that ends 200 m from its start swings out 660 m: a vessel lying 760 m off along that
    # line, her 160 m half-length towards it, is reached at the loop's far side (not by its end).
    loop = ShipMotion(RADIUS).to_states(
        np.zeros((1, 2)), np.zeros(1), np.array([[0.0, 200.0]]), np.array([math.pi])
    )
    far = loop.points[0][np.hypot(*loop.points[0].T).argmax()]
    assert np.hypot(*far) > 600.0 and np.hypot(*loop.points[0][-1]) == pytest.approx(200.0)
    out = far / np.hypot(*far) * (np.hypot(*far) + 100.0)
    lying = Vessel(float(out[0]), float(out[1]), math.atan2(*far), 0.0, 40.0, 4)
    validator = MotionValidator(water, own, [lying], cross_track_allowance_m=0.0)
    assert not validator.clear_of_targets(loop, np.zeros(1))[0]
