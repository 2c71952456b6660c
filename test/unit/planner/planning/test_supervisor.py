"""The planner node's decisions without ROS: one assessment per plan, the replanning parameters, the
goal and seed after NO_PATH, one plan at a time, late results dropped, the density class."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import shapely
from planner_fixtures import channel_area, own_ship, params, target

from garrt_enc.area.navigable_area import NavigableArea
from garrt_planner.density.experience import experience_class
from garrt_planner.density.grid import DensityGrid
from garrt_planner.encounter.colregs import Encounter, assess
from garrt_planner.planning import planner as planner_module
from garrt_planner.planning.planner import plan
from garrt_planner.planning.problem import PlanResult, Status
from garrt_planner.planning.replan_policy import ReplanParameters
from garrt_planner.planning.supervisor import (
    Picture,
    PlanJob,
    Report,
    Supervisor,
    SupervisorParameters,
    independent_copy,
    what_if_problem,
)
from garrt_planner.search.search_types import SearchParameters

AREA = channel_area(island=False)  # 2 km wide, 12 km long, north-south
ROUTE = np.array([[1000.0, 0.0], [1000.0, 11900.0]])
OWN = own_ship(1000.0, 300.0, 0.0, 12.0)  # northbound at 12 kn
HEAD_ON = target(1000.0, 6000.0, 180.0, 10.0, mmsi=7)  # southbound on the same line
PAST_M = 1500.0


def supervisor(**replan) -> Supervisor:
    return Supervisor(
        params(iterations=500, seed=5),
        SupervisorParameters(goal_past_encounter_m=PAST_M, replan=ReplanParameters(**replan)),
    )


def picture(time_s: float = 0.0, targets=(HEAD_ON,), own=OWN, grids=None, area=AREA) -> Picture:
    return Picture(own, time_s, list(targets), area, ROUTE, grids or {})


def predicted(vessel, elapsed_s: float):
    """The vessel dead-reckoned by `elapsed_s` (as the tracks predict it)."""
    east, north = vessel.position_at(elapsed_s)
    return dataclasses.replace(vessel, east=float(east), north=float(north))


def succeed(sup: Supervisor, job: PlanJob) -> None:
    assert sup.finished(job.job_id, PlanResult(Status.SUCCESS, "planned")) is not None


def test_the_plan_is_made_on_the_supervisors_assessment(monkeypatch):
    sup = supervisor()
    job = sup.step(picture(), clock_s=0.0)
    assert isinstance(job, PlanJob) and job.reason == "new encounter"
    (assessment,) = job.problem.assessments
    assert assessment.encounter == Encounter.HEAD_ON and assessment.target is HEAD_ON
    assert job.problem.targets == [HEAD_ON]

    def assessed_again(*args, **kwargs):
        raise AssertionError("plan() assessed the targets again")

    monkeypatch.setattr(planner_module, "assess", assessed_again)
    result = plan(job.problem, job.params)
    assert result.status == Status.SUCCESS and result.encounter == Encounter.HEAD_ON


def test_plan_refuses_an_assessment_of_other_targets():
    job = supervisor().step(picture(), clock_s=0.0)
    other = target(1500.0, 8000.0, 180.0, 10.0, mmsi=8)
    wrong = dataclasses.replace(job.problem, targets=[other])
    assert plan(wrong, job.params).status == Status.INVALID_INPUT


@pytest.mark.parametrize(("period_s", "replans"), [(10.0, True), (100.0, False)])
def test_replan_period(period_s, replans):
    sup = supervisor(period_s=period_s)
    succeed(sup, sup.step(picture(0.0), clock_s=0.0))
    assert sup.step(picture(5.0, [predicted(HEAD_ON, 5.0)]), clock_s=5.0) is None
    later = sup.step(picture(15.0, [predicted(HEAD_ON, 15.0)]), clock_s=15.0)
    assert isinstance(later, PlanJob) == replans
    if replans:
        assert "period" in later.reason


@pytest.mark.parametrize(("tolerance_m", "replans"), [(200.0, True), (500.0, False)])
def test_target_position_tolerance(tolerance_m, replans):
    sup = supervisor(target_position_tolerance_m=tolerance_m)
    succeed(sup, sup.step(picture(0.0), clock_s=0.0))
    moved = predicted(HEAD_ON, 5.0)
    moved = dataclasses.replace(moved, east=moved.east - 300.0)  # 300 m off its prediction
    later = sup.step(picture(5.0, [moved]), clock_s=5.0)
    assert isinstance(later, PlanJob) == replans
    if replans:
        assert "300 m from its predicted position" in later.reason


@pytest.mark.parametrize(("tolerance_deg", "replans"), [(10.0, True), (30.0, False)])
def test_target_course_tolerance(tolerance_deg, replans):
    sup = supervisor(target_course_tolerance_deg=tolerance_deg)
    succeed(sup, sup.step(picture(0.0), clock_s=0.0))
    turned = dataclasses.replace(predicted(HEAD_ON, 5.0), course=math.radians(180.0 - 20.0))
    later = sup.step(picture(5.0, [turned]), clock_s=5.0)
    assert isinstance(later, PlanJob) == replans
    if replans:
        assert "changed course" in later.reason


def test_after_no_path_the_goal_moves_along_the_route_and_the_seed_changes():
    sup = supervisor()
    (assessment,) = assess(OWN, [HEAD_ON])
    ahead_at_tcpa = OWN.north + OWN.speed * assessment.tcpa_s  # the route runs north through the own ship
    goals, seeds = [], []
    for _ in range(3):
        job = sup.step(picture(), clock_s=0.0)
        goals.append(job.problem.goal[1])
        seeds.append(job.params.search.seed)
        sup.finished(job.job_id, PlanResult(Status.NO_PATH, "none"))
    np.testing.assert_allclose(goals, ahead_at_tcpa + PAST_M * np.array([1, 2, 3]), atol=1e-6)
    assert seeds == [5, 6, 7]
    succeed(sup, sup.step(picture(), clock_s=0.0))  # a success ends the retries ...
    sup.replan_now()
    assert sup.step(picture(), clock_s=0.0).params.search.seed == 5  # ... and the seed is the user's again


def test_one_plan_at_a_time_even_when_the_policy_would_replan():
    sup = supervisor(period_s=1.0)
    job = sup.step(picture(0.0), clock_s=0.0)
    for t in (2.0, 4.0):  # the period has passed, but the first plan is still running
        assert sup.step(picture(t, [predicted(HEAD_ON, t)]), clock_s=t * 0.1) is None
    assert sup.busy
    sup.finished(job.job_id, PlanResult(Status.NO_PATH, "none"))
    retry = sup.step(picture(4.0, [predicted(HEAD_ON, 4.0)]), clock_s=0.5)
    assert retry.params.search.seed == job.params.search.seed + 1  # the NO_PATH counted before the retry


def test_a_result_after_its_timeout_is_dropped_and_the_situation_planned_afresh():
    planner = params(iterations=500)
    budgeted = dataclasses.replace(planner, search=dataclasses.replace(planner.search, time_budget_s=1.0))
    sup = Supervisor(budgeted, SupervisorParameters(deadline_margin_s=0.5))
    job = sup.step(picture(), clock_s=100.0)
    assert sup.step(picture(), clock_s=101.4) is None  # within budget + margin
    timeout = sup.step(picture(), clock_s=101.6)
    assert isinstance(timeout, Report) and timeout.status == Status.TIMEOUT
    assert sup.step(picture(), clock_s=102.0) is None  # reported once
    assert sup.finished(job.job_id, PlanResult(Status.SUCCESS, "late")) is None
    assert sup.counters.results_dropped == 1 and sup.counters.timeouts == 1
    again = sup.step(picture(), clock_s=102.5)
    assert isinstance(again, PlanJob) and again.job_id != job.job_id
    assert sup.finished(again.job_id, PlanResult(Status.SUCCESS, "in time")).message == "in time"


def test_a_result_of_an_abandoned_job_is_dropped_and_nothing_starts_before_it_is_back():
    sup = supervisor()
    job = sup.step(picture(), clock_s=0.0)
    sup.abandon()  # the node deactivated
    assert sup.step(picture(), clock_s=1.0) is None  # the job still plans on the chart: wait for it
    assert sup.finished(job.job_id, PlanResult(Status.SUCCESS, "after deactivate")) is None
    assert sup.counters.results_dropped == 1 and sup.counters.timeouts == 0
    assert isinstance(sup.step(picture(), clock_s=2.0), PlanJob)


def test_stand_on_and_no_risk_are_planned_once_per_situation():
    sup = supervisor()
    far = target(1900.0, 11000.0, 0.0, 5.0, mmsi=9)  # ahead, same way, slower: no risk within 1 nmi
    job = sup.step(picture(targets=[far]), clock_s=0.0)
    assert job.reason == "no risk" and job.problem.goal == (1000.0, 11900.0)  # the end of the route
    sup.finished(job.job_id, PlanResult(Status.NO_RISK, "route"))
    assert sup.step(picture(targets=[far]), clock_s=1.0) is None
    from_port = target(0.0, 2000.0, 90.0, 12.0, mmsi=10)  # crossing from port, DCPA ~500 m: stand on
    job = sup.step(picture(targets=[from_port]), clock_s=2.0)
    assert job.reason == "stand on"


def test_no_chart_is_reported_once():
    sup = supervisor()
    first = sup.step(picture(area=None), clock_s=0.0)
    assert isinstance(first, Report) and first.status == Status.NO_CHART
    assert sup.step(picture(area=None), clock_s=1.0) is None
    assert isinstance(sup.step(picture(), clock_s=2.0), PlanJob)


def test_a_new_replanning_setting_applies_without_replanning_a_new_planner_setting_replans():
    sup = supervisor()
    succeed(sup, sup.step(picture(0.0), clock_s=0.0))
    sup.configure(sup.planner, dataclasses.replace(sup.params, replan=ReplanParameters(period_s=50.0)))
    assert sup.step(picture(5.0, [predicted(HEAD_ON, 5.0)]), clock_s=5.0) is None  # not forced
    sup.configure(sup.planner, dataclasses.replace(sup.params, replan=ReplanParameters(period_s=4.0)))
    job = sup.step(picture(5.0, [predicted(HEAD_ON, 5.0)]), clock_s=5.0)
    assert "period of 4 s" in job.reason  # the new period applies at the next assessment
    succeed(sup, job)
    sup.configure(dataclasses.replace(sup.planner, w1=3.0), sup.params)
    job = sup.step(picture(6.0, [predicted(HEAD_ON, 6.0)]), clock_s=6.0)
    assert job.reason == "new encounter" and job.params.w1 == 3.0


def grid(min_draught_m: float) -> DensityGrid:
    return DensityGrid(55.5, 10.5, 0.0, 0.0, 100.0, np.ones((3, 3)), 100.0, 100.0, min_draught_m, 10)


@pytest.mark.parametrize(
    ("classes", "own_draught", "chosen", "deep_enough"),
    [
        # N_D: vessels at least as deep as the own ship, so the shallowest class at or above it
        ((3.0, 6.0, 9.0, 12.0), 9.5, 12.0, True),
        ((3.0, 6.0, 9.0, 12.0), 9.0, 9.0, True),
        ((3.0, 6.0, 9.0, 12.0), 2.0, 3.0, True),
        # none that deep: the deepest there is, said so
        ((3.0, 6.0), 9.5, 6.0, False),
        ((0.0,), 9.5, 0.0, False),
    ],
)
def test_the_density_class_is_the_shallowest_at_or_above_the_own_draught(
    classes, own_draught, chosen, deep_enough
):
    choice = experience_class(classes, own_draught)
    assert (choice.min_draught_m, choice.deep_enough) == (chosen, deep_enough)
    assert ("includes shallower vessels" in choice.describe()) != deep_enough
    grids = {d: grid(d) for d in classes}
    own = dataclasses.replace(OWN, draught=own_draught)
    job = supervisor().step(picture(own=own, grids=grids), clock_s=0.0)
    assert job.experience == choice and job.problem.density is grids[chosen]
    problem, what_if_choice = what_if_problem(AREA, own, (1000.0, 9000.0), [], grids)
    assert problem.density is grids[chosen] and what_if_choice == choice and problem.plan_without_risk


def test_without_grids_there_is_no_density_class():
    assert experience_class([], 9.0) is None
    job = supervisor().step(picture(grids={}), clock_s=0.0)
    assert job.experience is None and job.problem.density is None


def test_the_what_if_area_has_geometry_of_its_own():
    copy = independent_copy(AREA)
    assert copy.geometry is not AREA.geometry and shapely.equals(copy.geometry, AREA.geometry)
    assert shapely.is_prepared(copy.geometry) and copy.draught_m == AREA.draught_m
    assert np.array_equal(copy.triangles, AREA.triangles)


def test_the_stop_hook_ends_the_search_and_changes_nothing_while_it_says_go_on():
    job = supervisor().step(picture(), clock_s=0.0)  # 500 iterations, no time budget
    plain = plan(job.problem, job.params)
    asked = []
    watched = plan(job.problem, job.params, stop=lambda iterations, best: asked.append(best) or False)
    assert np.array_equal(plain.points, watched.points) and plain.cost == watched.cost
    assert len(asked) == plain.iterations == 500
    # the progress reported is the whole track's, the reaction straight included: even unshortened,
    # the plan handed out is never costlier than the last best cost reported
    asked.clear()
    unshortened = dataclasses.replace(job.params, shortcut=False)
    whole = plan(job.problem, unshortened, stop=lambda iterations, best: asked.append(best) or False)
    reported = [c for c in asked if math.isfinite(c)]
    assert reported and whole.cost <= reported[-1] + 1e-6
    stopped = plan(job.problem, job.params, stop=lambda iterations, best: iterations >= 120)
    assert stopped.iterations == 120


def test_the_goal_on_the_route_keeps_the_tracks_margin_from_the_shore():
    """A route that hugs the shore closer than the track's margin (half the beam plus the
    cross-track allowance): the goal is put where the planner can take it, further along."""
    hugging = np.array(
        [[1000.0, 0.0], [1000.0, 1000.0], [1995.0, 2000.0], [1995.0, 11000.0], [1000.0, 11900.0]]
    )
    job = supervisor().step(Picture(OWN, 0.0, [HEAD_ON], AREA, hugging, {}), clock_s=0.0)
    assert isinstance(job, PlanJob)
    east, north = job.problem.goal
    # the channel's east shore is at 2000 m; the margin is at least half the beam
    assert east < 2000.0 - 0.5 * OWN.beam and north > 11000.0, job.problem.goal
    assert plan(job.problem, job.params).status == Status.SUCCESS


@pytest.mark.parametrize(
    "field, value",
    [
        ("beam_m", math.inf),
        ("beam_m", math.nan),
        ("length", -3.0),
        ("length", 1e200),
        ("yaw_time_constant_s", math.nan),
    ],
)
def test_an_own_ship_that_cannot_be_planned_from_gets_its_goal_and_the_planners_refusal(field, value):
    """The goal's margin comes from the own ship; one with a broken beam or length (or one so long
    that its margin overflows) has none, and the plan the supervisor starts is refused as invalid
    input, not raised out of the assessment."""
    own = dataclasses.replace(OWN, **{field: value})
    job = supervisor().step(Picture(own, 0.0, [HEAD_ON], AREA, ROUTE, {}), clock_s=0.0)
    assert isinstance(job, PlanJob)
    assert plan(job.problem, job.params).status == Status.INVALID_INPUT


def test_a_give_way_vessel_that_does_not_act_escalates_rule_17():
    """A target crossing from port on a collision course keeps its course and speed. The own ship
    stands on once, keeps assessing, and acts when TCPA is down to 360 s (17(a)(ii))."""
    sup = supervisor()
    meet_s, v = 700.0, 10.0 * 1852.0 / 3600.0  # both at (1000, 300 + U 700) at t = 700 s
    crossing = target(1000.0 - v * meet_s, OWN.north + OWN.speed * meet_s, 90.0, 10.0, mmsi=12)
    first = sup.step(picture(0.0, [crossing]), clock_s=0.0)
    assert first.reason == "stand on"
    sup.finished(first.job_id, PlanResult(Status.STAND_ON, "stand on"))
    for t in range(1, 400):  # both keep course and speed
        own_now = dataclasses.replace(OWN, north=OWN.north + OWN.speed * t)
        step = sup.step(picture(float(t), [predicted(crossing, t)], own=own_now), clock_s=float(t))
        if step is not None:
            break
    assert isinstance(step, PlanJob) and "STAND_ON_MAY_ACT" in step.reason
    assert meet_s - t == pytest.approx(360.0, abs=1.0)  # the named threshold, as the rule text has it


@pytest.mark.parametrize("change", ["settings", "chart", "route"])
def test_a_replan_asked_for_while_a_job_runs_is_not_lost(change):
    sup = supervisor()
    job = sup.step(picture(0.0), clock_s=0.0)
    if change == "settings":
        sup.configure(dataclasses.replace(sup.planner, w1=2.0), sup.params)
    else:  # what planner_node does on a new chart or route
        sup.replan_now()
    succeed(sup, job)  # the old job's result comes back after the request
    again = sup.step(picture(1.0, [predicted(HEAD_ON, 1.0)]), clock_s=1.0)
    assert isinstance(again, PlanJob) and again.reason == "new encounter"


def test_a_route_ending_in_unsafe_water_still_gets_a_plan_to_its_farthest_navigable_point():
    """The route runs 2 km past the channel's north end (12 km): the goal is the last route point the
    track's margin allows, below 12 km, and the reason says so."""
    sup = supervisor()
    long_route = np.array([[1000.0, 0.0], [1000.0, 14000.0]])
    job = sup.step(Picture(OWN, 0.0, [], AREA, long_route, {}), clock_s=0.0)
    assert isinstance(job, PlanJob) and "not navigable" in job.reason
    margin = planner_module.MotionValidator(AREA, OWN).water_margin_m
    assert 12000.0 - margin - 50.0 <= job.problem.goal[1] <= 12000.0 - margin  # within one search step


@pytest.mark.parametrize("age_s, rate", [(0.0, 1.0), (2.0, 1.0), (0.5, 20.0)])
def test_the_first_turn_waits_for_the_plan_to_reach_the_ship(age_s, rate):
    """The ship sails on while its state ages and the search runs (budget seconds of wall time, rate
    times as many on a simulation's clock): the reaction straight covers that, then the yaw lag."""
    budget_s = 1.0
    sup = Supervisor(
        dataclasses.replace(params(iterations=500, seed=5), search=SearchParameters(time_budget_s=budget_s)),
        SupervisorParameters(goal_past_encounter_m=PAST_M),
    )
    job = sup.step(dataclasses.replace(picture(), state_age_s=age_s, clock_rate=rate), clock_s=0.0)
    yaw_lag_s = 0.7 * OWN.length / OWN.speed  # Nomoto T' = 0.7 (the documented default)
    back_by_s = budget_s + sup.params.deadline_margin_s  # a result later than this is dropped
    expected_m = OWN.speed * (age_s + back_by_s * rate + yaw_lag_s)
    assert job.problem.own_ship.reaction_distance == pytest.approx(expected_m)
    track = plan(job.problem, job.params).track
    assert track.rows[0, 1] == 0.0 and track.length[0] >= expected_m - 1e-6  # the first turn no sooner


def test_a_plan_out_of_too_shallow_water_is_held_to_the_water_it_was_planned_in():
    """The own ship lies in water the rule calls too shallow (its south 2 km, say by a survey term): the
    job carries the charted-only water, its plan is made there, and the next assessments keep it (it
    is not replanned each second as running through water the rule does not have)."""
    strict = NavigableArea.from_geometry(
        AREA.geometry - shapely.box(0.0, 0.0, 2000.0, 2000.0), AREA.frame, AREA.draught_m, AREA.clearance_m
    )
    sup = supervisor()
    shallow = dataclasses.replace(picture(0.0, area=strict), charted_area=AREA)
    job = sup.step(shallow, clock_s=0.0)
    assert job.problem.charted_area is AREA and job.problem.area is strict
    result = plan(job.problem, job.params)
    assert result.status == Status.SUCCESS and result.charted_depths_only, result.message
    assert sup.finished(job.job_id, result) is result
    for t in (1.0, 2.0, 3.0):
        own_now = dataclasses.replace(OWN, north=OWN.north + OWN.speed * t)
        later = dataclasses.replace(
            picture(t, [predicted(HEAD_ON, t)], own=own_now, area=strict), charted_area=AREA
        )
        assert sup.step(later, clock_s=t) is None


def test_out_of_too_shallow_water_a_route_is_planned_again_in_the_rules_water():
    """No target at risk: the route out of the shallows is planned once by the charted depths; once
    the own ship is clear of them it is planned again in the rule's water (not held to its end)."""
    strict = NavigableArea.from_geometry(
        AREA.geometry - shapely.box(0.0, 0.0, 2000.0, 2000.0), AREA.frame, AREA.draught_m, AREA.clearance_m
    )
    sup = supervisor()
    first = sup.step(dataclasses.replace(picture(0.0, [], area=strict), charted_area=AREA), clock_s=0.0)
    result = plan(first.problem, first.params)
    assert result.status == Status.NO_RISK and result.charted_depths_only, result.message
    sup.finished(first.job_id, result)
    for t, north in ((1.0, 306.0), (400.0, 2800.0)):  # still in the shallows, then 800 m out of them
        own_now = dataclasses.replace(OWN, north=north)
        step = sup.step(
            dataclasses.replace(picture(t, [], own=own_now, area=strict), charted_area=AREA), clock_s=t
        )
    assert isinstance(step, PlanJob) and not plan(step.problem, step.params).charted_depths_only
