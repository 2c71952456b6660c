"""Property tests on the real chart (NOAA US4MD81M): every path planned between random points of
the deep channel, with and without a target, passes the independent verifier on the unsimplified chart."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from planner_fixtures import verified

from garrt_planner.encounter.kinematics import OwnShip, Vessel
from garrt_planner.planning.planner import plan
from garrt_planner.planning.problem import PlannerParameters, PlanningProblem, Status
from garrt_planner.search.search_types import SearchParameters

GEOFILTER = (-76.50, 38.60, -76.38, 38.84)


@pytest.fixture(scope="module")
def areas(chesapeake_chart):
    from garrt_enc.area.builder import build_navigable_area
    from garrt_enc.chart.under_keel import UnderKeelClearance

    chart = chesapeake_chart
    simplified, _ = build_navigable_area(
        chart, UnderKeelClearance.charted_only(9.5, 0.5), GEOFILTER, simplify_m=10.0
    )
    raw, _ = build_navigable_area(
        chart, UnderKeelClearance.charted_only(9.5, 0.5), GEOFILTER, simplify_m=0.0, origin=simplified.frame
    )
    return simplified, raw


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31), course=st.floats(0.0, 360.0), with_target=st.booleans())
def test_random_plans_on_the_real_chart_pass_the_verifier(areas, seed, course, with_target):
    simplified, raw = areas
    rng = np.random.default_rng(seed)
    start, goal = simplified.triangulation_sampler().sample(2, rng)
    own = OwnShip(start[0], start[1], math.radians(course), 6.0, 180.0, 0, 9.5, 500.0)
    targets = []
    if with_target:  # a ship coming the other way down the middle of the straight line
        middle, heading = 0.5 * (start + goal), math.atan2(*(start - goal))
        targets = [Vessel(middle[0] + 300.0, middle[1], heading, 4.0, 150.0, 7)]
    problem = PlanningProblem(simplified, own, tuple(goal), targets, plan_without_risk=True)
    params = PlannerParameters(
        w1=0.0, search=SearchParameters(max_iterations=2500, time_budget_s=None, seed=seed)
    )
    result = plan(problem, params)
    assert result.status in (
        Status.SUCCESS,
        Status.NO_RISK,
        Status.NO_PATH,
        Status.STAND_ON,
        Status.START_NOT_NAVIGABLE,
        Status.GOAL_NOT_NAVIGABLE,
    ), result.message
    if result.status in (Status.NO_PATH, Status.START_NOT_NAVIGABLE, Status.GOAL_NOT_NAVIGABLE):
        assert result.points is None and result.waypoints == []
        return
    check = verified(result.waypoint_rows, own, tuple(goal), raw.geometry, targets, result.status.name)
    assert check.violations == [], [str(v) for v in check.violations]
    assert check.min_clearance_m >= 0.0
    assert result.cost == pytest.approx(result.length_m)
