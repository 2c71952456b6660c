"""Conduct in closed loop (no ROS): the supervisor and the planner decide each second, the own ship sails
what they publish by garrt_ais_sim's model and track controller, and what happened is measured from
the sailed states alone (planning.encounter_sim)."""

from __future__ import annotations

import math

import numpy as np
import shapely
from planner_fixtures import FRAME

from garrt_enc.area.navigable_area import NavigableArea
from garrt_planner.encounter.kinematics import OwnShip, Vessel
from garrt_planner.planning.encounter_sim import EncounterSetup, SimTarget, on_collision_course, simulate
from garrt_planner.planning.problem import PlannerParameters
from garrt_planner.search.search_types import SearchParameters

OPEN_WATER = NavigableArea.from_geometry(shapely.box(-20_000.0, -20_000.0, 20_000.0, 20_000.0), FRAME, 9.0)
OWN = OwnShip(0.0, 0.0, 0.0, 6.0, 150.0, 0, 8.0, 400.0)  # northbound at 6 m/s
ROUTE = np.array([[0.0, 0.0], [0.0, 18_000.0]])
FAST = PlannerParameters(search=SearchParameters(time_budget_s=0.25))


def _run(target: Vessel, duration_s: float = 900.0):
    run = simulate(EncounterSetup(OPEN_WATER, OWN, ROUTE, [SimTarget(target)], duration_s, FAST))
    return run, run.outcomes[0]


def test_a_target_that_never_gives_way_is_passed_outside_its_zone_after_standing_on_and_rule_17():
    """Crossing from port at 5 m/s on a collision course, meeting in 600 s; it keeps course and speed."""
    crossing = on_collision_course(OWN, math.radians(90.0), 5.0, 600.0, 100.0, mmsi=5)
    run, outcome = _run(crossing)
    encounters = [e.encounters.get(5, "") for e in run.events]
    first_stand_on = encounters.index("CROSSING_STAND_ON")
    acting = [i for i, name in enumerate(encounters) if name in ("STAND_ON_MAY_ACT", "STAND_ON_MUST_ACT")]
    assert acting and first_stand_on < acting[0], encounters  # a stand-on phase, then the escalation
    assert run.events[acting[0]].time_s >= 600.0 - 360.0 - 1.0  # not before the named TCPA of 360 s
    assert not outcome.entered_zone and outcome.zone_ratio > 1.0, outcome
    assert run.first_action.direction == "starboard"  # 17(c): not to port for a vessel on the port side


def test_a_stopped_vessel_beside_the_route_is_passed_outside_its_zone():
    """Lying stopped 100 m to port of the route, 3 km ahead, with a meaningless course field."""
    stopped = Vessel(-100.0, 3000.0, math.radians(200.0), 0.0, 150.0, 6)
    run, outcome = _run(stopped, duration_s=800.0)
    assert any(e.encounters.get(6) == "NOT_UNDER_WAY" for e in run.events)
    # its zone: the circle of 4 L around it (heading unknown), kept by the whole sailed track
    distance = np.hypot(run.own[:, 0] - stopped.east, run.own[:, 1] - stopped.north)
    assert distance.min() >= 4.0 * 150.0, distance.min()
    assert not run.grounded_s
