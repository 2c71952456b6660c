"""The closed-loop encounter simulation, on cases whose answers are worked out by hand."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import shapely
from planner_fixtures import FRAME

from garrt_enc.area.navigable_area import NavigableArea
from garrt_planner.encounter.kinematics import OwnShip, Vessel
from garrt_planner.planning.encounter_sim import (
    ACTION_DEVIATION_M,
    EncounterSetup,
    Event,
    GiveWay,
    SimTarget,
    at_bearing_on_collision_course,
    first_alteration,
    grounded_times,
    on_collision_course,
    own_ship_on_route,
    simulate,
    target_at,
    target_outcome,
)
from garrt_planner.planning.problem import PlannerParameters
from garrt_planner.search.search_types import SearchParameters

OPEN_WATER = NavigableArea.from_geometry(shapely.box(-20_000.0, -20_000.0, 20_000.0, 20_000.0), FRAME, 9.0)
SPEED = 6.0  # m/s
OWN = OwnShip(0.0, 0.0, 0.0, SPEED, 150.0, 0, 8.0, 400.0)
ROUTE = np.array([[0.0, 0.0], [0.0, 18_000.0]])
FAST = PlannerParameters(search=SearchParameters(time_budget_s=0.25))


def setup(targets=(), duration_s=600.0) -> EncounterSetup:
    return EncounterSetup(OPEN_WATER, OWN, ROUTE, list(targets), duration_s, FAST)


def test_without_targets_the_ship_sails_its_straight_route_at_its_speed():
    run = simulate(setup(duration_s=500.0))
    assert run.times[-1] == 500.0
    np.testing.assert_allclose(run.own[-1, :2], [0.0, SPEED * 500.0], atol=0.5)  # U t along the route
    assert [e.status for e in run.events] == ["NO_RISK"]
    assert run.first_action is None and run.grounded_s == [] and run.outcomes == []


def test_before_any_plan_the_ship_sails_its_route_round_its_bends():
    ship = own_ship_on_route(OWN, np.array([[0.0, 0.0], [0.0, 3000.0], [3000.0, 3000.0]]))  # north, then east
    for _ in range(800):
        ship.advance(1.0)
    # 4800 m sailed. The 90 deg turn of radius R = 400 m is shorter than the corner by 2 R - R pi / 2, so
    # the ship is that much past 1800 m along the eastward leg (the controller settling onto it within 20 m).
    assert ship.state.north == pytest.approx(3000.0, abs=20.0)
    assert ship.state.east == pytest.approx(1800.0 + 2 * 400.0 - 400.0 * math.pi / 2, abs=20.0)


def test_a_target_crossing_outside_the_risk_limit_passes_at_the_cpa_worked_out_by_hand():
    # Own (0, 0) north at 6 m/s; target (8000, 10000) west at 8 m/s. Relative position r0 = (8000, 10000),
    # velocity v = (-8, -6): DCPA = |r0 x v| / |v| = |8000 * -6 - 10000 * -8| / 10 = 3200 m (beyond 1 nmi:
    # no risk, the own ship stands on its route), TCPA = -r0 . v / |v|^2 = 124000 / 100 = 1240 s.
    crossing = Vessel(8000.0, 10_000.0, math.radians(270.0), 8.0, 100.0, 7)
    run = simulate(setup([SimTarget(crossing)], duration_s=1800.0))
    outcome = run.outcomes[0]
    assert outcome.cpa_m == pytest.approx(3200.0, abs=1.0)
    assert outcome.cpa_time_s == pytest.approx(1240.0, abs=1.0)
    # At the CPA the target is at (-1920, 10000), the own ship at (0, 7440): each has the other on its port side.
    assert outcome.passing == "port-to-port"
    # The own ship crosses the target's track (north 10000) at t = 10000 / 6 s, the target then at
    # 8000 - 8 * 10000 / 6 = -5333 m east: the own ship 5333 m astern of it.
    assert outcome.crossed_ahead_m == pytest.approx(-5333.3, abs=1.0)
    assert not outcome.entered_zone and run.first_action is None


def test_the_ship_follows_the_plans_it_is_given():
    head_on = Vessel(0.0, 6000.0, math.pi, SPEED, 100.0, 3)
    run = simulate(setup([SimTarget(head_on)], duration_s=300.0))
    assert any(e.followed and e.deviation_m > ACTION_DEVIATION_M for e in run.events)
    assert run.first_action is not None
    assert np.abs(run.own[:, 0]).max() > 100.0  # the recorded ship left the route's line


@pytest.mark.parametrize(
    ("course_deg", "own_east", "own_course_deg", "own_north", "inside", "ratio"),
    [
        (0.0, 150.0, 0.0, None, True, 150.0 / 160.0),  # target north: 3.2 L / 2 = 160 m athwartships
        (0.0, 170.0, 0.0, None, False, 170.0 / 160.0),
        (0.0, None, 90.0, 390.0, True, 390.0 / 400.0),  # 8 L / 2 = 400 m along its course
        (0.0, None, 90.0, 410.0, False, 410.0 / 400.0),
        (90.0, 390.0, 0.0, None, True, 390.0 / 400.0),  # target east: its long axis east-west
        (90.0, None, 90.0, 170.0, False, 170.0 / 160.0),
    ],
)
def test_the_comfort_zone_is_8_by_3_2_lengths_along_the_targets_course(
    course_deg, own_east, own_course_deg, own_north, inside, ratio
):
    times = np.arange(0.0, 401.0, 1.0)
    along = -1000.0 + 5.0 * times  # the own ship passes the stopped target's centre at t = 200 s
    if own_east is not None:  # sailing north at a fixed east
        own = np.column_stack([np.full_like(times, own_east), along])
    else:  # sailing east at a fixed north
        own = np.column_stack([along, np.full_like(times, own_north)])
    own = np.column_stack([own, np.full_like(times, math.radians(own_course_deg)), np.full_like(times, 5.0)])
    target = np.tile([0.0, 0.0, math.radians(course_deg), 0.0], (len(times), 1))
    outcome = target_outcome(times, own, target, Vessel(0.0, 0.0, math.radians(course_deg), 0.0, 100.0, 1))
    assert outcome.entered_zone == inside
    assert outcome.zone_ratio == pytest.approx(ratio, rel=1e-6)
    assert outcome.target_side is None  # a stopped target sees no side


def test_a_target_giving_way_turns_at_its_rate_then_holds_its_new_course():
    vessel = Vessel(0.0, 0.0, 0.0, 5.0, 100.0, 1)
    target = SimTarget(vessel, GiveWay(at_s=100.0, alteration_deg=40.0))
    # integrated by small steps, independently of the arc's closed form
    dt, position, course = 0.001, np.zeros(2), 0.0
    for t in np.arange(0.0, 200.0, dt):
        rate = math.radians(1.0) if 100.0 <= t < 140.0 else 0.0
        mid = course + 0.5 * rate * dt
        position = position + 5.0 * dt * np.array([math.sin(mid), math.cos(mid)])
        course += rate * dt
    at = target_at(target, 200.0)
    np.testing.assert_allclose([at.east, at.north], position, atol=0.05)
    assert math.degrees(at.course) == pytest.approx(40.0)
    assert target_at(target, 50.0).north == pytest.approx(250.0)


def test_the_first_alteration_is_read_from_the_heading_after_the_first_deviating_plan():
    times = np.arange(0.0, 300.0, 1.0)
    heading = np.where(times < 50.0, 0.0, np.minimum(times - 50.0, 35.0))  # 35 deg to starboard from t = 50
    own = np.column_stack([np.zeros((len(times), 2)), np.radians(heading), np.full(len(times), 6.0)])
    route_plan = Event(10.0, "STAND_ON", "", followed=True, deviation_m=ACTION_DEVIATION_M - 1.0)
    evasion = Event(40.0, "SUCCESS", "", followed=True, deviation_m=500.0)
    alteration = first_alteration(times, own, [route_plan, evasion])
    assert (alteration.time_s, alteration.direction) == (40.0, "starboard")
    assert alteration.size_deg == pytest.approx(35.0)
    own[:, 2] = -own[:, 2]
    assert first_alteration(times, own, [evasion]).direction == "port"
    assert first_alteration(times, own, [route_plan]) is None


@pytest.mark.parametrize(
    ("east", "course_deg", "aground"),
    [(500.0, 0.0, False), (985.0, 0.0, True), (940.0, 90.0, False), (960.0, 90.0, True)],
)
def test_a_grounding_is_the_hull_outside_the_water(east, course_deg, aground):
    area = NavigableArea.from_geometry(shapely.box(0.0, 0.0, 1000.0, 5000.0), FRAME, 9.0)
    ship = OwnShip(
        0.0, 0.0, 0.0, 5.0, 100.0, 0, 8.0, 300.0, 40.0
    )  # 40 m beam: 20 m each side, 50 m to the bow
    own = np.array([[east, 2000.0, math.radians(course_deg), 5.0]])
    assert grounded_times(np.array([7.0]), own, ship, area) == ([7.0] if aground else [])


def test_starting_on_a_targets_track_line_and_leaving_it_to_one_side_is_no_crossing():
    times = np.arange(0.0, 301.0, 1.0)
    # the own ship sails north on the line of a target coming south (a hair west of it), then alters to the east
    east = np.where(times < 50.0, -1e-9, 5.0 * (times - 50.0))
    own = np.column_stack([east, 6.0 * times, np.zeros_like(times), np.full_like(times, 6.0)])
    target = np.column_stack([np.zeros_like(times), 4000.0 - 6.0 * times, np.full_like(times, math.pi),
                              np.full_like(times, 6.0)])  # fmt: skip
    outcome = target_outcome(times, own, target, Vessel(0.0, 4000.0, math.pi, 6.0, 100.0, 1))
    assert outcome.crossed_ahead_m is None
    assert outcome.passing == "port-to-port"  # the own ship east of a southbound target: its port side


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"route": np.array([[0.0, 0.0]])}, "at least two finite"),
        ({"route": np.array([[0.0, 0.0], [math.nan, 1.0]])}, "at least two finite"),
        ({"duration_s": 0.5}, "at least one assessment period"),
        ({"duration_s": math.inf}, "finite"),
        ({"targets": [SimTarget(Vessel(0.0, 5000.0, math.pi, 5.0, 100.0, OWN.mmsi))]}, "distinct MMSI"),
    ],
)
def test_a_setup_that_cannot_be_sailed_is_refused_with_its_reason(change, words):
    with pytest.raises(ValueError, match=words):
        simulate(dataclasses.replace(setup(), **change))


SKEWED = Vessel(1000.0, -500.0, math.radians(37.0), 6.0, 150.0, 0)  # off the origin and the axes


def _positions_at(vessel: Vessel, t: float) -> np.ndarray:
    return np.array([vessel.east + vessel.speed * t * math.sin(vessel.course),
                     vessel.north + vessel.speed * t * math.cos(vessel.course)])  # fmt: skip


def test_a_target_on_a_collision_course_meets_the_own_ship_at_the_time_asked():
    target = on_collision_course(SKEWED, math.radians(250.0), 4.0, 600.0, 100.0, 5)
    np.testing.assert_allclose(_positions_at(target, 600.0), _positions_at(SKEWED, 600.0), atol=1e-6)
    assert (math.degrees(target.course), target.speed, target.length, target.mmsi) == pytest.approx(
        (250.0, 4.0, 100.0, 5)
    )


@pytest.mark.parametrize(
    ("bearing_deg", "speed", "same_way", "similar_course"),
    [(30.0, 6.0, False, False), (-25.0, 3.0, False, False), (20.0, 3.0, True, True), (20.0, 3.0, False, False),
     (120.0, 9.0, False, True)],
)  # fmt: skip
def test_a_target_at_a_bearing_keeps_that_bearing_until_it_meets_the_own_ship(bearing_deg, speed, same_way,
                                                                             similar_course):  # fmt: skip
    target = at_bearing_on_collision_course(
        SKEWED, math.radians(bearing_deg), speed, 600.0, 100.0, 5, same_way
    )
    assert target.speed == pytest.approx(speed)
    for t in (0.0, 300.0):
        sight = _positions_at(target, t) - _positions_at(SKEWED, t)
        seen = math.degrees(math.atan2(sight[0], sight[1])) - 37.0
        assert math.remainder(seen - bearing_deg, 360.0) == pytest.approx(0.0, abs=1e-6)
    np.testing.assert_allclose(_positions_at(target, 600.0), _positions_at(SKEWED, 600.0), atol=1e-6)
    # of two courses that meet the own ship from ahead, `same_way` takes the one within 90 deg of its own
    assert (abs(math.remainder(target.course - SKEWED.course, 2 * math.pi)) < math.pi / 2) == similar_course


def test_a_slow_target_cannot_meet_the_own_ship_from_astern():
    with pytest.raises(ValueError, match="no course"):
        at_bearing_on_collision_course(SKEWED, math.radians(180.0), 3.0, 600.0, 100.0, 5)
