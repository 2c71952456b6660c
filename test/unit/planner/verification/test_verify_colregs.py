"""The verifier's own COLREGs: obligations from the rule text, rule 18, comfort zones with the hull's
extent for every status, the passing sides and the closest approach it reports."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from planner_fixtures import polyline_rows

from garrt_enc.units import KNOT_M_S
from garrt_planner.verification.check import verify_waypoints
from garrt_planner.verification.rules import Obligation, RuleParameters, obligation
from garrt_planner.verification.ship import Target, own_ship

WATER = shapely.box(-10000.0, -10000.0, 10000.0, 10000.0)
EVERY_RANGE = RuleParameters(risk_dcpa_m=math.inf, risk_tcpa_s=math.inf)  # obligations alone, any distance
OWN = own_ship(0.0, 0.0, 0.0, 6.0, 100.0, 8.0, 0.0, beam=20.0, allowance_m=10.0)  # north at 6 m/s


def _target_at(
    bearing_deg: float, course_deg: float, speed: float = 5.0, distance: float = 3000.0, **kw
) -> Target:
    """A target seen `bearing_deg` off the own bow (north), on a true course."""
    b = math.radians(bearing_deg)
    return Target(
        distance * math.sin(b), distance * math.cos(b), math.radians(course_deg), speed, 150.0, 9, **kw
    )


@pytest.mark.parametrize(
    ("bearing", "course", "expected"),
    [
        (0.0, 180.0, Obligation.HEAD_ON),  # 14(a): dead ahead, reciprocal
        (15.0, 180.0, Obligation.HEAD_ON),  # 14(c): the own ship 15 deg off her bow, within 6 + 10
        (-15.0, 180.0, Obligation.HEAD_ON),  # ... on either side: never stand on in doubt
        (17.0, 180.0, Obligation.GIVE_WAY),  # 17 deg off her bow, beyond 6 + 10: a crossing from starboard
        (-17.0, 180.0, Obligation.STAND_ON),  # ... from port
        (3.0, 195.0, Obligation.HEAD_ON),  # 15 deg off reciprocal: in the band
        (3.0, 197.0, Obligation.GIVE_WAY),  # 17 deg off: crossing
        # 14(b): she has the own ship 3 deg off her bow (18 - 15), her masthead lights nearly in line
        (18.0, 195.0, Obligation.HEAD_ON),
        (18.0, 165.0, Obligation.GIVE_WAY),  # the own ship 33 deg off her bow: one sidelight, crossing
        (22.0, 195.0, Obligation.GIVE_WAY),  # beyond a point of the bow and the band: not nearly ahead
        (45.0, 270.0, Obligation.GIVE_WAY),  # 15: crossing from starboard
        (-45.0, 90.0, Obligation.STAND_ON),  # 15: crossing from port: stand on (17)
    ],
)
def test_the_obligation_follows_rules_14_and_15(bearing, course, expected):
    assert obligation(OWN, _target_at(bearing, course), EVERY_RANGE) == expected


def test_rule_13_by_the_sector_abaft_the_beam():
    slower_ahead = _target_at(0.0, 0.0, speed=3.0)  # the own ship comes up from dead astern of her
    assert obligation(OWN, slower_ahead, EVERY_RANGE) == Obligation.OVERTAKING
    faster_astern = Target(0.0, -3000.0, 0.0, 9.0, 150.0, 9)  # she comes up from astern of the own ship
    assert obligation(OWN, faster_astern, EVERY_RANGE) == Obligation.STAND_ON


@pytest.mark.parametrize(
    ("nav_status", "expected"),
    [
        (0, Obligation.STAND_ON),  # under way using engine, crossing from port
        (1, Obligation.OBSTACLE),  # at anchor
        (2, Obligation.KEEP_OUT_OF_WAY),  # not under command
        (3, Obligation.KEEP_OUT_OF_WAY),  # restricted in her ability to manoeuvre
        (4, Obligation.KEEP_OUT_OF_WAY),  # constrained by her draught
        (5, Obligation.OBSTACLE),  # moored
        (6, Obligation.OBSTACLE),  # aground
        (7, Obligation.KEEP_OUT_OF_WAY),  # engaged in fishing
        (8, Obligation.KEEP_OUT_OF_WAY),  # under way sailing
    ],
)
def test_rule_18_by_the_navigational_status(nav_status, expected):
    """A target crossing from port on a collision course: stand-on by rule 15 only when under way
    using her engine; the statuses of rule 18 and of vessels not under way override the geometry."""
    from_port = Target(
        -300.0, 3000.0, math.pi / 2.0, 0.6, 150.0, 9, nav_status
    )  # meets at (0, 3000) at 500 s
    assert obligation(OWN, from_port, RuleParameters()) == expected


def test_a_stopped_vessel_is_an_obstacle_whatever_her_course():
    for course in (90.0, 200.0, 270.0):
        stopped = _target_at(-2.0, course, speed=0.4 * KNOT_M_S)  # below 0.5 kn: makes no way
        assert obligation(OWN, stopped, RuleParameters()) == Obligation.OBSTACLE
    far_off = Target(3000.0, 3000.0, 0.0, 0.0, 150.0, 9)  # 3 km abeam of the course line: no risk
    assert obligation(OWN, far_off, RuleParameters()) == Obligation.NONE


def _violations(points, targets, status="SUCCESS", own=OWN, rules=None):
    goal = tuple(points[-1])
    return verify_waypoints(polyline_rows(points), own, goal, WATER, targets, status, rules).violations


def test_a_status_the_rules_do_not_give_is_a_violation():
    straight = [[0.0, 0.0], [0.0, 9000.0]]
    head_on = Target(300.0, 5000.0, math.pi, 4.0, 150.0, 7)
    messages = [str(v) for v in _violations(straight, [head_on], "STAND_ON")]
    assert any(
        m.startswith("colregs: status STAND_ON but target 7 asks the own ship to act") for m in messages
    )
    assert any(
        m.startswith("colregs: status NO_RISK but target 7")
        for m in map(str, _violations(straight, [head_on], "NO_RISK"))
    )
    far_from_port = Target(-6000.0, 3000.0, math.pi / 2.0, 6.0, 50.0, 8)  # crosses 6 km behind the own ship
    assert _violations(straight, [far_from_port], "STAND_ON") == []


@pytest.mark.parametrize(("meet_s", "flagged"), [(250.0, True), (900.0, False)])
def test_a_stand_on_plan_is_held_outside_the_comfort_zones_too(meet_s, flagged):
    """A crossing from port on a collision course, both ships at 6 m/s meeting at (0, 6 meet_s): the
    stand-on track runs through her zone. Entered within the 300 s a stand-on plan is held to (meeting at
    250 s), the verifier says so; entered later (meeting at 900 s: the zone's 600 m half length closes
    at 8.5 m/s, some 830 s in), the plan is one the own ship sails only while the other may still act."""
    from_port = Target(-6.0 * meet_s, 6.0 * meet_s, math.pi / 2.0, 6.0, 150.0, 8)
    kinds = [v.kind for v in _violations([[0.0, 0.0], [0.0, 9000.0]], [from_port], "STAND_ON")]
    assert kinds == (["domain"] if flagged else [])


@pytest.mark.parametrize(("offset", "inside"), [(5.0, True), (21.0, False)])
def test_the_zone_is_checked_with_the_hulls_extent(offset, inside):
    """A stopped target of 100 m (zone semi-minor 160 m) beside a straight: the centreline passes
    `offset` m outside the zone; half the 20 m beam plus the 10 m allowance is 20 m."""
    target = Target(160.0 + offset, 5000.0, 0.0, 0.0, 100.0, 4)
    check = verify_waypoints(
        polyline_rows([[0.0, 0.0], [0.0, 9000.0]]), OWN, (0.0, 9000.0), WATER, [target], "SUCCESS"
    )
    assert any(v.kind == "domain" for v in check.violations) == inside
    (approach,) = check.approaches
    assert approach.distance_m == pytest.approx(160.0 + offset, abs=0.5)  # abeam of her at north 5000
    assert approach.time_s == pytest.approx(5000.0 / 6.0, abs=0.5)
    assert approach.zone_clearance_m == pytest.approx(offset - 20.0, abs=0.05)
    assert approach.inside_zone == inside


def test_crossing_ahead_of_a_give_way_target_is_judged_by_the_named_limit():
    """Own ship north at 10 m/s; a target from starboard heading west at 4 m/s. A detour west makes
    the own ship cross the target's track (north = 3000) ahead of it."""
    own = own_ship(0.0, 0.0, 0.0, 10.0, 180.0, 9.0, 0.0)
    target = Target(1600.0, 3000.0, 1.5 * math.pi, 4.0, 60.0, 5)
    assert obligation(own, target, RuleParameters()) == Obligation.GIVE_WAY

    def crossing_violations(detour_east: float, limit: float) -> list[str]:
        path = [[0.0, 0.0], [detour_east, 1500.0], [detour_east, 4500.0], [0.0, 6000.0]]
        found = _violations(path, [target], own=own, rules=RuleParameters(crossing_ahead_m=limit))
        return [v.message for v in found if v.kind == "colregs"]

    # the own ship reaches north = 3000 at t = (hypot(e, 1500) + 1500) / 10; the target is then at
    # east = 1600 - 4 t: the own ship crosses (1600 - 4 t) - e ahead of it
    east = -400.0
    ahead = 1600.0 - 4.0 * (math.hypot(east, 1500.0) + 1500.0) / 10.0 - east
    assert crossing_violations(east, limit=ahead + 50.0)
    assert not crossing_violations(east, limit=ahead - 50.0)


def test_head_on_is_passed_port_to_port():
    head_on = Target(0.0, 6000.0, math.pi, 5.0, 50.0, 3)  # dead ahead
    to_port = [[0.0, 0.0], [0.0, 1000.0], [-600.0, 2500.0], [-600.0, 9000.0]]  # passes her starboard side
    to_starboard = [[0.0, 0.0], [0.0, 1000.0], [600.0, 2500.0], [600.0, 9000.0]]
    assert [v.kind for v in _violations(to_port, [head_on])] == ["colregs"]
    assert _violations(to_starboard, [head_on]) == []


def test_the_closest_approach_is_reported_for_each_target():
    """Own ship north at 6 m/s, a target west at 4 m/s from (2000, 3000): relative motion closed form."""
    target = Target(2000.0, 3000.0, 1.5 * math.pi, 4.0, 50.0, 11)
    check = verify_waypoints(polyline_rows([[0.0, 0.0], [0.0, 9000.0]]), OWN, (0.0, 9000.0), WATER, [target])
    rel, vel = np.array([2000.0, 3000.0]), np.array([-4.0, -6.0])  # target minus own
    t = -rel @ vel / (vel @ vel)
    (approach,) = check.approaches
    assert approach.time_s == pytest.approx(t, abs=0.3)
    assert approach.distance_m == pytest.approx(np.linalg.norm(rel + t * vel), abs=0.5)
