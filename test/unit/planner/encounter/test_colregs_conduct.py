"""Conduct when traffic does not behave: vessels not under way and rule 18, rule 17's escalation when
the give-way vessel does not act, doubt (rule 14(c)), the first alteration to starboard, and the
swept hull kept out of the comfort zones.

Expected classes come from the rule text and the ITU-R M.1371 table of navigational statuses, written
out here; distances are hand-computed from the zone's documented size (8 L x 3.2 L, centred).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from planner_fixtures import KNOT, own_ship, params, problem, sailed, target

from garrt_enc.area.navigable_area import NavigableArea
from garrt_enc.local_frame import LocalFrame
from garrt_planner.encounter.colregs import (
    Encounter,
    assess,
    classify,
    last_moment_tcpa_s,
    starboard_preferred,
)
from garrt_planner.encounter.kinematics import OwnShip, Vessel
from garrt_planner.planning.planner import plan
from garrt_planner.planning.problem import Status
from garrt_planner.planning.setup import plan_validator, reaction_straight
from garrt_planner.planning.staged_search import with_preferences
from garrt_planner.search.motion_validator import MotionValidator

OPEN = NavigableArea.from_geometry(
    shapely.box(-20_000.0, -20_000.0, 20_000.0, 20_000.0), LocalFrame(55.5, 10.5), draught_m=9.0
)
OWN = own_ship(0.0, 0.0, 0.0, 12.0)  # northbound at 12 kn, 180 m

# ITU-R M.1371-5, table 45 (navigational status), and what COLREGs rules 3, 13 and 18 make of each
# for a power-driven vessel under way meeting the vessel head-on.
STATUS_CLASS = {
    0: Encounter.HEAD_ON,  # under way using engine
    1: Encounter.NOT_UNDER_WAY,  # at anchor
    2: Encounter.KEEP_OUT_OF_WAY,  # not under command (rule 18(a)(i))
    3: Encounter.KEEP_OUT_OF_WAY,  # restricted in her ability to manoeuvre (18(a)(ii))
    4: Encounter.KEEP_OUT_OF_WAY,  # constrained by her draught (18(d): avoid impeding)
    5: Encounter.NOT_UNDER_WAY,  # moored
    6: Encounter.NOT_UNDER_WAY,  # aground
    7: Encounter.KEEP_OUT_OF_WAY,  # engaged in fishing (18(a)(iii))
    8: Encounter.KEEP_OUT_OF_WAY,  # under way sailing (18(a)(iv))
    9: Encounter.HEAD_ON,  # reserved (HSC): no status that changes the rules
    10: Encounter.HEAD_ON,  # reserved (WIG)
    11: Encounter.HEAD_ON,  # power-driven vessel towing astern (regional use)
    12: Encounter.HEAD_ON,  # power-driven vessel pushing ahead or towing alongside (regional use)
    13: Encounter.HEAD_ON,  # reserved
    14: Encounter.HEAD_ON,  # AIS-SART, MOB, EPIRB
    15: Encounter.HEAD_ON,  # not defined (default)
}


def _ahead(status: int, speed_kn: float = 10.0, course_deg: float = 180.0) -> Vessel:
    return Vessel(0.0, 4000.0, math.radians(course_deg), speed_kn * KNOT, 150.0, 7, nav_status=status)


@pytest.mark.parametrize("status", sorted(STATUS_CLASS))
def test_each_navigational_status_gets_its_rule(status):
    (a,) = assess(OWN, [_ahead(status)])
    assert a.at_risk and a.encounter == STATUS_CLASS[status]


@pytest.mark.parametrize("cog_deg", [90.0, 200.0, 270.0])
def test_a_stopped_vessel_is_not_under_way_whatever_its_course_field(cog_deg):
    """3 km ahead, 100 m to port, 0.2 kn: the course means nothing; at 0.6 kn it is under way again."""
    stopped = Vessel(-100.0, 3000.0, math.radians(cog_deg), 0.2 * KNOT, 150.0, 8)
    (a,) = assess(OWN, [stopped])
    assert a.encounter == Encounter.NOT_UNDER_WAY and a.target.speed == 0.0
    assert a.tcpa_s == pytest.approx(3000.0 / (12.0 * KNOT), rel=1e-3)  # lying still: only the own ship moves
    moving = Vessel(-100.0, 3000.0, math.radians(cog_deg), 0.6 * KNOT, 150.0, 8)
    assert classify(OWN, moving) != Encounter.NOT_UNDER_WAY


def test_rule_13_goes_before_rule_18():
    """A vessel not under command overtaking the own ship from astern is still the overtaking one."""
    astern = Vessel(0.0, -2000.0, 0.0, 20.0 * KNOT, 150.0, 9, nav_status=2)
    assert classify(OWN, astern) == Encounter.OVERTAKEN


def test_a_plan_keeps_the_hull_out_of_a_stopped_vessels_round_zone():
    """A vessel lying stopped 3 km ahead, 100 m to port, heading unknown: its zone is the circle of 4 L
    around it, so every point of the sailed hull keeps 4 L = 600 m from it."""
    stopped = Vessel(-100.0, 3000.0, math.radians(200.0), 0.0, 150.0, 8)
    prob = problem(OPEN, OWN, (0.0, 8000.0), [stopped], plan_without_risk=False)
    result = plan(prob, params(iterations=3000))
    assert result.status == Status.SUCCESS and result.encounter == Encounter.NOT_UNDER_WAY, result.message
    positions, _ = sailed(result, OWN.speed)
    half_beam = 0.5 * OWN.beam
    assert np.linalg.norm(positions - stopped.position, axis=1).min() >= 4.0 * 150.0 + half_beam


# ---- rule 17 -----------------------------------------------------------------------------------
def _from_port(tcpa_s: float, give_way_deg: float = 0.0) -> Vessel:
    """A 150 m vessel crossing from port at 10 kn on course 090, on a collision course with the own
    ship at `tcpa_s` (both at the point (0, U tcpa) then); `give_way_deg` turns it to starboard."""
    u, v = OWN.speed, 10.0 * KNOT
    meet = np.array([0.0, u * tcpa_s])
    start = meet - v * tcpa_s * np.array([1.0, 0.0])
    course = math.radians(90.0 + give_way_deg)
    return Vessel(float(start[0]), float(start[1]), course, v, 150.0, 11)


def test_rule_17_stands_on_then_may_act_then_must_act():
    relative_speed = math.hypot(12.0 * KNOT, 10.0 * KNOT)
    # 17(b): the own ship's reaction time, a quarter turn at its radius, and the zone's 8 L passed
    last = OWN.yaw_time_constant + 0.5 * math.pi * OWN.turning_radius / OWN.speed + 8 * 150.0 / relative_speed
    assert last_moment_tcpa_s(OWN, _from_port(600.0)) == pytest.approx(last, rel=1e-9)
    stages = {tcpa: assess(OWN, [_from_port(tcpa)])[0].encounter for tcpa in (600.0, 300.0, last - 5.0)}
    assert stages == {
        600.0: Encounter.CROSSING_STAND_ON,  # keep course and speed (17(a)(i))
        300.0: Encounter.STAND_ON_MAY_ACT,  # within 360 s and still heading into the zone (17(a)(ii))
        last - 5.0: Encounter.STAND_ON_MUST_ACT,  # 17(b)
    }


def test_a_give_way_vessel_that_acts_leaves_the_own_ship_standing_on():
    """Turned 60 deg to starboard, the target's relative track misses the zone: no escalation."""
    (a,) = assess(OWN, [_from_port(300.0, give_way_deg=60.0)])
    assert a.encounter in (Encounter.CROSSING_STAND_ON, Encounter.NONE)


def test_an_escalation_is_held_until_the_target_is_past():
    """Once acting under rule 17, the own ship goes on acting even when its alteration has cleared the
    target's track (it would otherwise steer back into it)."""
    target_now = _from_port(300.0)
    (first,) = assess(OWN, [target_now])
    altered = OwnShip(OWN.east, OWN.north, math.radians(60.0), OWN.speed, OWN.length, 0, 9.0, 400.0)
    (later,) = assess(altered, [target_now], held={target_now.mmsi: first.encounter})
    assert first.encounter == Encounter.STAND_ON_MAY_ACT and later.encounter == Encounter.STAND_ON_MAY_ACT


def test_acting_under_rule_17_passes_outside_the_zone_and_first_alters_to_starboard():
    """17(c): the target is on the own port side, so the own ship does not alter to port."""
    crossing = _from_port(300.0)
    result = plan(
        problem(OPEN, OWN, (0.0, 9000.0), [crossing], plan_without_risk=False), params(iterations=3000)
    )
    assert result.status == Status.SUCCESS and result.encounter == Encounter.STAND_ON_MAY_ACT, result.message
    positions, times = sailed(result, OWN.speed)
    assert _outside_zone(positions, times, crossing)
    assert _first_alteration_deg(result) > 0.0  # to starboard


# ---- rule 14(c) --------------------------------------------------------------------------------
def test_doubt_is_judged_against_the_route_ahead():
    """A target 4 km away on the bearing 025, on course 205: 25 deg off the bow and off reciprocal for
    the own course 000, beyond the doubt band (a crossing), but dead ahead on the reciprocal of the
    route's coming leg of 025: head-on."""
    coming_leg = math.radians(25.0)
    target_ahead = Vessel(
        4000.0 * math.sin(coming_leg),
        4000.0 * math.cos(coming_leg),
        math.radians(205.0),
        10.0 * KNOT,
        150.0,
        5,
    )
    assert classify(OWN, target_ahead) == Encounter.CROSSING_GIVE_WAY
    assert classify(OWN, target_ahead, courses_ahead=[coming_leg]) == Encounter.HEAD_ON


# ---- the first alteration and the hull ---------------------------------------------------------
MULTI = [
    [target(0.0, 6000.0, 180.0, 10.0, mmsi=1)],  # head-on
    [target(0.0, 6000.0, 180.0, 10.0, mmsi=1), target(2500.0, 4000.0, 270.0, 8.0, mmsi=2)],  # + from starboard
    [target(120.0, 5000.0, 185.0, 12.0, mmsi=1), target(-3000.0, 3500.0, 90.0, 6.0, mmsi=2)],  # + from port
    [target(2600.0, 2600.0, 270.0, 12.0, mmsi=1), target(-50.0, 7000.0, 180.0, 15.0, mmsi=2),
     target(-2500.0, 5000.0, 120.0, 8.0, mmsi=3)],
]  # fmt: skip


# Two converging targets for which the search, left free, first alters to port (found among random
# encounters converging on one point).
MULTI.append([target(1132.68, -265.58, 349.4, 13.3, mmsi=1), target(-2332.44, 1086.03, 30.6, 10.4, mmsi=2)])


@pytest.mark.parametrize(
    "targets", MULTI, ids=["head-on", "head-on+starboard", "head-on+port", "three", "free: port"]
)
def test_a_give_way_vessel_first_alters_to_starboard(targets):
    result = plan(
        problem(OPEN, OWN, (0.0, 12000.0), targets, plan_without_risk=False), params(iterations=3000)
    )
    assert result.status == Status.SUCCESS, result.message
    positions, times = sailed(result, OWN.speed)
    assert _first_alteration_deg(result) > 0.0
    assert all(_outside_zone(positions, times, t) for t in targets)


@pytest.mark.parametrize(
    "slower",
    [target(-150.0, 2500.0, 0.0, 5.0, mmsi=1), target(150.0, 2500.0, 358.0, 5.0, mmsi=1)],
    ids=["a little to port", "a little to starboard"],
)
def test_overtaking_first_alters_to_starboard_where_the_water_allows(slower):
    """Rule 13 leaves the side free; the plan still first alters to starboard and passes her on her
    starboard side, as a master would (and as the vessel overtaken expects), also where port would be
    the shorter way round."""
    prob = problem(OPEN, OWN, (0.0, 12000.0), [slower], plan_without_risk=False)
    result = plan(prob, params(iterations=3000))
    assert result.status == Status.SUCCESS and result.encounter == Encounter.OVERTAKING, result.message
    positions, times = sailed(result, OWN.speed)
    assert _first_alteration_deg(result) > 0.0
    assert _outside_zone(positions, times, slower)
    assert _abeam_sides(positions, times, slower) == [1.0]


def test_an_overtaken_vessel_is_asked_to_be_passed_on_her_starboard_side():
    """Where rule 13 leaves the side free, the tries before the last ask for the side a master takes:
    a northbound vessel 2.5 km ahead is passed 600 m to her east (her starboard side), not her west."""
    slower = target(0.0, 2500.0, 0.0, 5.0, length=100.0, mmsi=1)
    assessments = assess(OWN, [slower])
    assert assessments[0].encounter == Encounter.OVERTAKING
    rules = starboard_preferred(assessments)
    starts = np.array([[600.0, 0.0], [-600.0, 0.0]])
    for side_rules, expected in ((rules, [True, False]), ([], [True, True])):
        validator = MotionValidator(OPEN, OWN, [slower], side_rules)
        past = validator.motion.to_points(starts, np.zeros(2), starts + [0.0, 12000.0])
        assert validator.clear_of_targets(past, np.zeros(2)).tolist() == expected


def _abeam_sides(positions: np.ndarray, times: np.ndarray, tgt: Vessel) -> list[float]:
    """The side of the target (+1 her starboard, -1 her port) on which each sailed crossing of her beam
    line lies (plain trigonometry in her frame)."""
    rel = positions - (tgt.position + times[:, None] * tgt.velocity)
    ahead = np.array([math.sin(tgt.course), math.cos(tgt.course)])
    x, y = rel @ ahead, rel @ np.array([ahead[1], -ahead[0]])
    crossings = np.flatnonzero(np.sign(x[1:]) != np.sign(x[:-1]))
    return [float(np.sign(y[i])) for i in crossings]


def test_in_open_water_the_plan_passes_at_the_preferred_distance_after_a_readily_apparent_alteration():
    """Head-on in open water: every sailed point keeps the preferred 0.5 nmi (926 m) from the target's
    centre, and the first alteration is at least 30 deg (rule 8(b))."""
    head_on = target(0.0, 6000.0, 180.0, 10.0, mmsi=1)
    result = plan(
        problem(OPEN, OWN, (0.0, 12000.0), [head_on], plan_without_risk=False), params(iterations=3000)
    )
    assert result.status == Status.SUCCESS and "at least 926 m" in result.message, result.message
    positions, times = sailed(result, OWN.speed)
    centre = head_on.position + times[:, None] * head_on.velocity
    assert np.linalg.norm(positions - centre, axis=1).min() >= 926.0 - 1.0  # the chord error of the sampling
    assert _first_alteration_deg(result) >= 30.0 - 0.5


def test_in_confined_water_the_preferences_give_way_to_the_comfort_zone():
    """A 1.2 km wide channel, a head-on target on its centreline: 926 m, or even 463 m, abeam of the
    target's centre does not fit beside it, so the plan keeps the zone alone and does not claim more."""
    channel = NavigableArea.from_geometry(
        shapely.box(-600.0, -1000.0, 600.0, 14000.0), LocalFrame(55.5, 10.5), 9.0
    )
    head_on = target(0.0, 6000.0, 180.0, 8.0, length=100.0, mmsi=1)
    result = plan(
        problem(channel, OWN, (0.0, 12000.0), [head_on], plan_without_risk=False), params(iterations=3000)
    )
    assert result.status == Status.SUCCESS and "at least" not in result.message, result.message
    positions, times = sailed(result, OWN.speed)
    assert _outside_zone(positions, times, head_on)


def test_a_motion_from_the_unaltered_track_may_not_turn_to_port_first():
    validator = MotionValidator(OPEN, OWN, starboard_first=True)
    on_track = np.array([[0.0, 500.0], [0.0, 500.0]])
    motions = validator.motion.to_points(
        on_track, np.zeros(2), np.array([[-2000.0, 3000.0], [2000.0, 3000.0]])
    )
    assert validator.valid(motions, np.zeros(2)).tolist() == [False, True]
    altered = validator.motion.to_points(
        np.array([[300.0, 500.0]]), np.zeros(1), np.array([[-2000.0, 3000.0]])
    )
    assert validator.valid(altered, np.zeros(1)).tolist() == [True]  # off the track: already altered


def test_a_jog_of_a_degree_to_starboard_does_not_open_the_way_to_port():
    """After a 1 deg turn to starboard held for 1.5 km, the ship is 26 m off its track and no
    alteration is seen yet (5 deg is one a radar observer sees): the next turn to port is still the
    first alteration and refused. After a 35 deg alteration to starboard, a turn to port is free."""
    validator = MotionValidator(OPEN, OWN, starboard_first=True)
    jogged = np.array([[26.0, 1500.0]])
    motions = validator.motion.to_points(jogged, np.radians([1.0]), np.array([[-2000.0, 4000.0]]))
    assert validator.valid(motions, np.zeros(1)).tolist() == [False]
    seen = validator.motion.to_points(jogged, np.radians([35.0]), np.array([[-2000.0, 4000.0]]))
    assert validator.valid(seen, np.zeros(1)).tolist() == [True]
    slight = validator.motion.to_points(jogged, np.radians([1.0]), np.array([[0.0, 4000.0]]))
    assert validator.valid(slight, np.zeros(1)).tolist() == [True]  # back 1.6 deg: no alteration to port


def test_the_swept_hull_is_kept_out_of_the_zone():
    """The own ship sails north past a southbound target's beam. Relative to the target it moves along
    the zone's major axis at the lateral offset d, so its centreline clears the zone grown to hold the
    hull iff d >= 1.6 L + g, g = half the beam + cross-track allowance + chord error."""
    tgt = Vessel(0.0, 4000.0, math.pi, 10.0 * KNOT, 150.0, 3)
    validator = MotionValidator(OPEN, OWN, [tgt])
    g = validator.water_margin_m
    assert g > 0.5 * OWN.beam + 10.0  # half the beam and at least the minimum allowance

    def clear(offset: float) -> bool:
        start = np.array([[-offset, 0.0]])
        motion = validator.motion.to_points(start, np.zeros(1), np.array([[-offset, 8000.0]]))
        return bool(validator.clear_of_targets(motion, np.zeros(1))[0])

    assert not clear(1.6 * 150.0 + 5.0)  # the case: the centreline 5 m outside the bare zone
    assert not clear(1.6 * 150.0 + g - 1.0) and clear(1.6 * 150.0 + g + 1.0)


def _outside_zone(positions: np.ndarray, times: np.ndarray, tgt: Vessel) -> bool:
    """Every sailed point outside the target's 8 L x 3.2 L ellipse at its time (plain trigonometry)."""
    centre = tgt.position + times[:, None] * tgt.velocity
    ahead = np.array([math.sin(tgt.course), math.cos(tgt.course)])
    rel = positions - centre
    x, y = rel @ ahead, rel @ np.array([ahead[1], -ahead[0]])
    return bool(((x / (4.0 * tgt.length)) ** 2 + (y / (1.6 * tgt.length)) ** 2 >= 1.0).all())


def _first_alteration_deg(result) -> float:
    """The first course change of the plan, signed (+ starboard): the first leg whose course differs
    from the first leg's (the own course), relative to it, from the waypoints alone."""
    points = np.array([[w.east, w.north] for w in result.waypoints])
    d = np.diff(points, axis=0)
    course = np.degrees(np.arctan2(d[:, 0], d[:, 1]))
    change = (course - course[0] + 180.0) % 360.0 - 180.0
    altered = np.flatnonzero(np.abs(change) > 0.5)
    assert len(altered), "the track never alters course"
    return float(change[altered[0]])


def test_a_margin_dropped_at_the_start_holds_again_once_the_ship_is_out_of_it():
    """A 100 m vessel lying still heading north at the origin: bare zone 400 x 160 m. Grown by 60 m it is
    550 x 220 m (scaled by 1 + 60 / 160). The own ship starts 190 m east of it, inside the grown zone and
    outside the bare one, held to the bare zone only until it is out."""
    still = Vessel(0.0, 0.0, 0.0, 0.0, 100.0, 4, heading=0.0)
    own = OwnShip(190.0, 0.0, math.radians(90.0), 5.0, 60.0, 0, 5.0, 50.0)
    validator = MotionValidator(OPEN, own, [still], zone_growth_m=60.0, band_growth_m=0.0)
    assert validator.semi_axes.tolist() == [[550.0, 220.0]]

    def valid(start, course_deg, point) -> bool:
        motion = validator.motion.to_points(np.array([start]), np.array([math.radians(course_deg)]),
                                            np.array([point]))  # fmt: skip
        return bool(validator.clear_of_targets(motion, np.zeros(1))[0])

    assert valid((190.0, 0.0), 0.0, (190.0, 300.0))  # along the bare zone, never out of the band
    assert not valid((190.0, 0.0), 0.0, (140.0, 100.0))  # into the bare zone (155 m wide at 100 m)
    assert not valid((300.0, 0.0), 0.0, (190.0, 100.0))  # from outside into the grown zone (216 m at 100 m)
    # out of the band to the east (a turn of 50 m radius to 240 m), then back in at 200 m where the
    # grown zone is 215 m wide: refused; on north at 240 m, outside it: valid
    assert not valid((190.0, 0.0), 90.0, (200.0, 120.0))
    assert valid((190.0, 0.0), 90.0, (240.0, 150.0))


def test_a_route_that_bends_into_a_stand_on_targets_zone_is_acted_on():
    """A vessel crossing from port at 1.5 m/s, 45 deg on the port bow: on the own course the closest
    approach is 1.1 km, outside her zone (no escalation), but the route bends to port 500 m ahead and
    runs into her zone within 360 s. Standing on along it would be a collision course: the own ship acts
    (17(a)(ii)) and passes outside the zone."""
    crossing = Vessel(-1500.0, 1500.0, math.radians(90.0), 1.5, 100.0, 21)
    (seen,) = assess(OWN, [crossing])
    assert seen.encounter == Encounter.CROSSING_STAND_ON and 1000.0 < seen.dcpa_m < 1200.0
    prob = problem(OPEN, OWN, (-3000.0, 2500.0), [crossing], plan_without_risk=False)
    prob.nominal_route = [(0.0, 0.0), (0.0, 500.0), (-1500.0, 1500.0), (-3000.0, 2500.0)]
    result = plan(prob, params(iterations=3000))
    assert result.status == Status.SUCCESS and result.encounter == Encounter.STAND_ON_MAY_ACT, result.message
    positions, times = sailed(result, OWN.speed)
    assert _outside_zone(positions, times, crossing)


def test_the_preferred_distance_is_asked_only_of_targets_the_reaction_straight_keeps_it_from():
    """A vessel lying still 700 m ahead is nearer than the preferred 926 m already: not asked of her.
    One 4 km off to starboard, and a hundred 15 km off, keep it: asked of them."""
    near = Vessel(0.0, 700.0, 0.0, 0.0, 100.0, 1)
    far = [Vessel(4000.0, 2000.0, 0.0, 3.0, 100.0, 2)] + [
        Vessel(15000.0 * math.sin(b), 15000.0 * math.cos(b), b, 5.0, 100.0, 10 + i)
        for i, b in enumerate(np.linspace(0.0, 2.0 * math.pi, 100, endpoint=False))
    ]
    validator = MotionValidator(OPEN, OWN, [near, *far])
    asked = with_preferences(validator, reaction_straight(OWN), 926.0, 0.0).preferred_cpa_m
    assert asked[0] == 0.0 and np.all(asked[1:] == 926.0)


def test_a_vessel_overtaken_close_abeam_to_port_of_her_is_still_planned_for():
    """A 30 m vessel 65 m ahead and 150 m to starboard: the reaction straight already passes her beam on
    her port side, so her starboard side is not asked of the plan (what the ship cannot keep now is
    not asked of it), and the plan is made, not refused as a broken constraint."""
    close = target(150.0, 65.0, 0.0, 5.0, length=30.0, mmsi=1)
    result = plan(
        problem(OPEN, OWN, (0.0, 12000.0), [close], plan_without_risk=False), params(iterations=2000)
    )
    assert result.status == Status.SUCCESS, result.message


def test_rule_18_prefers_starboard_for_a_vessel_on_either_side():
    """Not under command, crossing 3 km off, from starboard or from port: the habit of a starboard
    alteration is asked in both (towards her stern from port, the own ship ran into her zone)."""
    from_starboard = Vessel(3000.0, 3000.0, math.radians(270.0), 5.0, 100.0, 1, nav_status=2)
    from_port = Vessel(-3000.0, 3000.0, math.radians(90.0), 5.0, 100.0, 2, nav_status=2)
    (a,) = assess(OWN, [from_starboard])
    (b,) = assess(OWN, [from_port])
    assert a.encounter == b.encounter == Encounter.KEEP_OUT_OF_WAY
    assert starboard_preferred([a]) == [] and starboard_preferred([b]) == []


def test_the_first_alteration_rule_ends_at_the_encounter():
    """Past the last closest approach (here 2 km along the track) a turn to port from the own course
    line is the way back, not a first alteration: refused 1.5 km along, free 5 km along."""
    validator = MotionValidator(OPEN, OWN, starboard_first=True, first_alteration_range_m=2000.0)
    starts = np.array([[26.0, 1500.0], [26.0, 5000.0]])
    motions = validator.motion.to_points(starts, np.radians([1.0, 1.0]), starts + [-2000.0, 2500.0])
    assert validator.valid(motions, np.zeros(2)).tolist() == [False, True]
    unbounded = MotionValidator(OPEN, OWN, starboard_first=True)
    assert unbounded.valid(motions, np.zeros(2)).tolist() == [False, False]


def test_a_plans_first_alteration_rule_holds_to_the_last_closest_approach():
    """Head-on 6 km ahead at 10 kn against 12 kn: the closest approach comes after 6000 / (22 kn) s,
    when the own ship is 12 / 22 of 6 km along its track."""
    head_on = target(0.0, 6000.0, 180.0, 10.0, mmsi=1)
    prob = problem(OPEN, OWN, (0.0, 12000.0), [head_on], plan_without_risk=False)
    validator, _ = plan_validator(prob, params(), assess(OWN, [head_on]))
    assert validator.first_alteration_range_m == pytest.approx(6000.0 * 12.0 / 22.0, rel=1e-6)
