"""The verifier's own COLREGs judgement: classes from the rules, statuses, crossing sides and what it shares."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from encounter_geometries import GEOMETRIES
from planner_fixtures import polyline_rows

from garrt_planner.encounter.colregs import ColregsParameters, Encounter
from garrt_planner.encounter.kinematics import OwnShip, Vessel
from garrt_planner.planning import verify
from garrt_planner.planning.verify import encounter_by_the_rules, verify_waypoints

EVERY_RANGE = ColregsParameters(dcpa_max_m=math.inf, tcpa_max_s=math.inf)  # classes alone, any distance
WATER = shapely.box(-10000.0, -10000.0, 10000.0, 10000.0)


def verify_points(points, own, goal, water, targets, status, rules=None) -> list:
    """The verifier's violations of an (east, north) polyline sailed by an own ship that turns on the spot."""
    return verify_waypoints(polyline_rows(points), 0.0, own, goal, water, targets, status, rules).violations


@pytest.mark.parametrize("geometry", GEOMETRIES, ids=[g.name for g in GEOMETRIES])
def test_the_verifier_classifies_by_the_rules(geometry):
    assert encounter_by_the_rules(geometry.own(), geometry.target(), EVERY_RANGE) == geometry.expected


def test_the_verifier_uses_the_risk_thresholds_it_is_given():
    own = Vessel(0.0, 0.0, 0.0, 6.0, 180.0)
    head_on = Vessel(300.0, 5000.0, math.pi, 4.0, 150.0)  # DCPA 300 m in 500 s
    assert encounter_by_the_rules(own, head_on, ColregsParameters()) == Encounter.HEAD_ON
    assert encounter_by_the_rules(own, head_on, ColregsParameters(dcpa_max_m=299.0)) == Encounter.NONE
    assert encounter_by_the_rules(own, head_on, ColregsParameters(tcpa_max_s=499.0)) == Encounter.NONE
    opening = Vessel(0.0, -3000.0, math.pi, 4.0, 150.0)
    assert encounter_by_the_rules(own, opening, ColregsParameters()) == Encounter.NONE


def test_a_status_that_the_rules_do_not_give_is_a_violation():
    own = OwnShip(0.0, 0.0, 0.0, 6.0, 180.0, 0, 9.0, 0.0)
    straight = np.array([[0.0, 0.0], [0.0, 9000.0]])
    head_on = Vessel(300.0, 5000.0, math.pi, 4.0, 150.0, 7)
    messages = [str(v) for v in verify_points(straight, own, (0.0, 9000.0), WATER, [head_on], "STAND_ON")]
    assert messages == ["colregs: status STAND_ON but the own ship must give way to target 7 (HEAD_ON)"]
    messages = [str(v) for v in verify_points(straight, own, (0.0, 9000.0), WATER, [head_on], "NO_RISK")]
    assert "colregs: status NO_RISK but target 7 is at risk (HEAD_ON)" in messages
    from_port = Vessel(-3000.0, 3000.0, math.pi / 2.0, 6.0, 150.0, 8)  # collision course from port
    assert verify_points(straight, own, (0.0, 9000.0), WATER, [from_port], "STAND_ON") == []


def test_crossing_ahead_of_a_give_way_target_is_judged_by_the_named_limit():
    """Own ship north at 10 m/s from the origin; a target from starboard heading west at 4 m/s crosses
    x = 0 at t = 400 s. A detour west makes the own ship cross the target's track (north = 3000) ahead of it."""
    own = OwnShip(0.0, 0.0, 0.0, 10.0, 180.0, 0, 9.0, 0.0)
    target = Vessel(1600.0, 3000.0, 1.5 * math.pi, 4.0, 60.0, 5)
    assert encounter_by_the_rules(own, target, ColregsParameters()) == Encounter.CROSSING_GIVE_WAY

    def crossing_violations(detour_east: float, limit: float) -> list[str]:
        path = np.array([[0.0, 0.0], [detour_east, 1500.0], [detour_east, 4500.0], [0.0, 6000.0]])
        rules = ColregsParameters(crossing_ahead_limit_m=limit)
        found = verify_points(path, own, (0.0, 6000.0), WATER, [target], "SUCCESS", rules)
        return [v.message for v in found if v.kind == "colregs"]

    # The own ship reaches north = 3000 at t = (hypot(e, 1500) + 1500) / 10; the target is then at
    # east = 1600 - 4 t, so the own ship crosses (1600 - 4 t) - e ahead of it when positive.
    east = -400.0
    t = (math.hypot(east, 1500.0) + 1500.0) / 10.0
    ahead = 1600.0 - 4.0 * t - east
    assert 0.0 < ahead  # a crossing about 780 m ahead of the target
    assert crossing_violations(east, limit=ahead + 50.0)  # within the limit: forbidden
    assert not crossing_violations(east, limit=ahead - 50.0)  # beyond it: no close-quarters crossing


def test_the_verifier_shares_only_rule_definitions_with_the_planner():
    """What verify.py takes from the planner's packages, and why it may: the numbers and names of the
    rules (sectors and thresholds, the encounter names, which encounters give way, the domain's
    size factors) and the scenario's reading and chart building. No classification, closed form,
    body-frame basis or problem translation of the planner."""
    allowed = {
        "garrt_planner.encounter.colregs": {"ColregsParameters", "Encounter", "GIVE_WAY"},
        "garrt_planner.encounter.kinematics": {"OwnShip", "Vessel"},  # plain records of position and motion
        "garrt_planner.encounter.target_domain": {"DOMAIN_LENGTH_FACTOR", "DOMAIN_WIDTH_FACTOR"},
        "garrt_planner.planning.scenario": {
            "GeoVessel",
            "Scenario",
            "load_area",
            "load_chart",
        },  # raw YAML and chart
        # how far the ship may stray from its track: the allowance the simulated ship is held to
        "garrt_planner.search.motion_validator": {"default_cross_track_allowance"},
    }
    tree = ast.parse(Path(verify.__file__).read_text())
    imported = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module.startswith("garrt_planner"):
            imported.setdefault(node.module, set()).update(alias.name for alias in node.names)
    assert imported == allowed
