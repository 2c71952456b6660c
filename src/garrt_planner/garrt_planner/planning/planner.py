"""Plan one encounter: validate, assess the targets (CPA/TCPA, COLREGs), search, make waypoints.

`plan(problem, params) -> PlanResult` is the whole offline and online use: `garrt plan` and the
planner node both call it. The statuses are the garrt_msgs/WaypointSequence constants.

Everything that is published is a track the own ship can sail: from its position on its current
course, turns of its turning radius, every point of the swept track (half the beam plus the
cross-track allowance to each side) in the navigable area, clear of the targets' comfort zones at the
times the ship passes. A nominal route that cannot be sailed so is never handed out.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable

import numpy as np

from garrt_enc.mesh.sampling import Sampler
from garrt_planner.encounter.colregs import (
    STAND_ON,
    Assessment,
    Encounter,
    acted_on,
    assess,
    starboard_preferred,
)
from garrt_planner.encounter.kinematics import Vessel
from garrt_planner.encounter.target_domain import points_in_domains
from garrt_planner.planning.problem import (
    CHARTED_DEPTHS_ONLY,
    PlannerParameters,
    PlanningProblem,
    PlanResult,
    Status,
    validate,
)
from garrt_planner.planning.setup import (
    plan_validator,
    reaction_straight,
    root_of,
    water_check,
)
from garrt_planner.planning.staged_search import StagedSearch, with_track
from garrt_planner.planning.track import fillet_track
from garrt_planner.search.motion_validator import MotionValidator
from garrt_planner.search.objective import Objective, grounding_aware_objective
from garrt_planner.search.steering import Curves

DEFAULT_PARAMETERS = PlannerParameters()
SHORTENING_SHARE = 0.05  # the last part of the time budget, kept for shortening the path


def _route_points(problem: PlanningProblem) -> np.ndarray:
    """The nominal route ahead of the own ship: from its vertex after the one nearest the own ship to the goal."""
    start = np.array([problem.own_ship.east, problem.own_ship.north])
    goal = np.asarray(problem.goal, float)
    route = np.asarray(problem.nominal_route or [], float).reshape(-1, 2)
    if len(route):
        route = route[int(np.linalg.norm(route - start, axis=1).argmin()) + 1 :]
    points = np.vstack([start, route, goal])
    keep = np.concatenate([[True], np.linalg.norm(np.diff(points, axis=0), axis=1) > 1e-6])
    return points[keep][1:]


def plan(
    problem: PlanningProblem,
    params: PlannerParameters = DEFAULT_PARAMETERS,
    sampler: Sampler | None = None,
    stop: Callable[[int, float], bool] | None = None,
) -> PlanResult:
    """Plan an evasive path (or say why there is none); planning_time_s is the wall time of it all.

    `sampler`: the search's uniform sampler of the water (default: `params.sampler` of the area).
    `stop(iterations, best cost)` is asked during the search, where its deadline is, with the cost of the
    whole track found so far (the reaction straight included): True ends it."""
    start = time.perf_counter()
    budget = params.search.time_budget_s
    # Set-up and search end before the last SHORTENING_SHARE of the budget, shortening at the budget:
    # only the final checks run past it.
    deadlines = (start + budget * (1.0 - SHORTENING_SHARE), start + budget) if budget else (None, None)
    result = _plan(problem, params, sampler, start, *deadlines, stop)
    fallback = _charted_fallback(problem, params) if result.status == Status.START_NOT_NAVIGABLE else None
    if fallback is not None:
        result = _out_of_shallow_water(result, _plan(fallback, params, sampler, start, *deadlines, stop))
    area = fallback.area if result.charted_depths_only else problem.area
    if not result.density_used and result.status != Status.INVALID_INPUT:
        reason = "no density" if problem.density is None else "w1 = 0"
        result.message += f" ({reason}: w1 has no effect, cost = w2 * length)"
    if area.under_keel and result.status != Status.INVALID_INPUT:
        result.message += f"; water: {area.under_keel}"  # which under-keel terms the water has
    result.planning_time_s = time.perf_counter() - start
    return result


def _charted_fallback(problem: PlanningProblem, params: PlannerParameters) -> PlanningProblem | None:
    """The problem in the charted-only water, when the own ship lies in water the area's rule calls too
    shallow (not merely heading for it), the goal is in the rule's water, and the charted-only water
    is of the same frame, draught and clearance and wider (a rule without margins has none to drop)."""
    charted, area, own = problem.charted_area, problem.area, problem.own_ship
    if charted is None or charted.frame != area.frame or charted.area_m2 <= area.area_m2:
        return None
    if (charted.draught_m, charted.clearance_m) != (area.draught_m, area.clearance_m):
        return None
    in_rule_water = water_check(area, own, params.cross_track_allowance_m)
    if in_rule_water(own.east, own.north) or not in_rule_water(*problem.goal):
        return None
    return dataclasses.replace(problem, area=charted, charted_area=None)


def _out_of_shallow_water(refused: PlanResult, result: PlanResult) -> PlanResult:
    """The own ship cannot be planned from in the area's water: the plan out of it made in the
    charted-only water (`result`), saying so; without one there either, the refusal stands."""
    if not result.waypoints:
        refused.message += f"; nor by the charted depths alone: {result.message}"
        return refused
    result.charted_depths_only = True
    result.message = (
        f"{CHARTED_DEPTHS_ONLY}: under the area's rule, {refused.message}; planned out of it by "
        f"the charted depths alone: {result.message}"
    )
    return result


def _refusal(
    problem: PlanningProblem, validator: MotionValidator, reaction: Curves
) -> tuple[Status, str] | None:
    """Why no track can be planned on this chart from this start to this goal, or None."""
    own, area = problem.own_ship, problem.area
    if area.draught_m < own.draught:
        return Status.NO_CHART, (
            f"the navigable area was made for a draught of {area.draught_m:g} m, the own ship's is "
            f"{own.draught:g} m: no chart for this ship"
        )
    margin = f"{validator.lateral_margin_m:.0f} m (half the beam + the cross-track allowance)"
    if not area.contains(own.east, own.north):
        return Status.START_NOT_NAVIGABLE, "own ship position is outside the navigable area"
    if not validator.point_clear(own.east, own.north):
        return (
            Status.START_NOT_NAVIGABLE,
            f"own ship is closer to unsafe water than the track margin of {margin}",
        )
    if not validator.track_in_water(reaction):
        return Status.START_NOT_NAVIGABLE, (
            f"own ship would come closer to unsafe water than {margin} within its reaction distance "
            f"({own.reaction_distance:.0f} m: a turn of the plan takes effect only there)"
        )
    if not validator.point_clear(*problem.goal):
        return (
            Status.GOAL_NOT_NAVIGABLE,
            f"goal is outside the navigable area or closer to unsafe water than {margin}",
        )
    if not area.connected((own.east, own.north), problem.goal):
        return (
            Status.NO_PATH,
            "the goal lies in water not connected to the own ship's position (for this draught)",
        )
    return None


def _plan(
    problem: PlanningProblem,
    params: PlannerParameters,
    sampler: Sampler | None,
    started_at: float,
    search_deadline: float | None,
    shortening_deadline: float | None,
    stop: Callable[[int, float], bool] | None = None,
) -> PlanResult:
    problem_error = validate(problem)
    if problem_error:
        return PlanResult(Status.INVALID_INPUT, problem_error)
    assessments = problem.assessments
    if assessments is None:
        assessments = assess(problem.own_ship, problem.targets, params.colregs, problem.held_encounters)
    elif not _of_targets(assessments, problem.targets):
        return PlanResult(Status.INVALID_INPUT, "the assessments given are not of the problem's targets")
    objective = grounding_aware_objective(params.w1, params.w2, problem.density)
    result = PlanResult(Status.SUCCESS, "", assessments, density_used=objective.uses_density)
    validator, inside = plan_validator(problem, params, assessments)
    result.turning_radius_m, result.lateral_margin_m = (
        problem.own_ship.turning_radius,
        validator.lateral_margin_m,
    )
    give_way = acted_on(assessments)
    reaction = reaction_straight(problem.own_ship)  # every track begins with it
    escalated = None if give_way else _escalated_on_route(problem, validator, assessments,
                                                          params.colregs.stand_on_act_tcpa_s, reaction)  # fmt: skip
    if escalated is not None:
        result.assessments = assessments = escalated
        validator, inside = plan_validator(problem, params, assessments)
        give_way = acted_on(assessments)
    refusal = _refusal(problem, validator, reaction) or _inside_a_domain(result, problem, give_way, inside)
    if refusal:
        result.status, result.message = refusal
        return result
    why = ""
    if give_way:
        result.encounter, result.target_mmsi = give_way[0].encounter, give_way[0].target.mmsi
    else:
        why = _no_give_way(
            result, problem, validator, objective, [a for a in assessments if a.at_risk], reaction
        )
        if result.track is not None:
            return result
    search = StagedSearch(problem, params, validator, objective, reaction, starboard_preferred(assessments), sampler,
                     started_at, stop)  # fmt: skip
    return search.into(result, search_deadline, shortening_deadline, _describe(give_way, why))


def _of_targets(assessments: list[Assessment], targets: list[Vessel]) -> bool:
    """Whether the assessments are of these targets, one each, in order (a target not under way is
    assessed lying where it is)."""
    return len(assessments) == len(targets) and all(
        (a.target.mmsi, a.target.east, a.target.north) == (t.mmsi, t.east, t.north)
        for a, t in zip(assessments, targets, strict=True)
    )


def _inside_a_domain(result: PlanResult, problem: PlanningProblem, give_way: list[Assessment],
                     inside: np.ndarray) -> tuple[Status, str] | None:  # fmt: skip
    """NO_PATH when the own ship is inside a comfort zone it must not be in: no search can start
    inside a domain, and standing on inside an at-risk target's is no answer."""
    assessments = result.assessments
    blocking = [i for i in inside if give_way or problem.plan_without_risk or assessments[i].at_risk]
    if not blocking:
        return None
    first = assessments[blocking[0]]
    result.encounter, result.target_mmsi = first.encounter, first.target.mmsi
    return Status.NO_PATH, f"own ship is already inside the comfort zone of target {first.target.mmsi}"


def _describe(give_way: list[Assessment], why: str) -> Callable[[PlanResult], str]:
    """The message of a searched track: whom it gives way to, or why a route without risk was searched."""
    rules = ", ".join(f"{a.target.mmsi} {a.encounter.name}" for a in give_way) or "none"

    def message(result: PlanResult) -> str:
        track = (f"{result.length_m:.0f} m, {len(result.waypoints)} waypoints, "
                 f"turns of {result.turning_radius_m:g} m")  # fmt: skip
        if result.preferred_cpa_m > 0.0:
            track += f", at least {result.preferred_cpa_m:.0f} m from every target"
        return f"path of {track}; give way to: {rules}" if give_way else f"{why}: planned route of {track}"

    return message


def _no_give_way(
    result: PlanResult,
    problem: PlanningProblem,
    validator: MotionValidator,
    objective: Objective,
    at_risk: list[Assessment],
    reaction: Curves,
) -> str:
    """NO_RISK or STAND_ON: the nominal route as the track when the ship can sail it (result.track set);
    otherwise the reason, for the message of the route to be searched."""
    if at_risk:
        status, why = Status.STAND_ON, "own ship is the stand-on vessel: keep course and speed"
        result.encounter, result.target_mmsi = at_risk[0].encounter, at_risk[0].target.mmsi
    else:
        status, why = Status.NO_RISK, "no target poses a risk"
    result.status = status
    track = _route_track(problem, reaction)
    # a stand-on vessel keeps its course and speed (rule 17): only the water decides
    sailable = track is not None and validator.track_in_water(track)
    if sailable and (not problem.plan_without_risk or status == Status.STAND_ON):
        result.message = why + ": the waypoints are the nominal route"
        with_track(result, problem, track, validator, objective)
        return why
    if not sailable:  # never hand out a route the ship cannot sail in safe water: search one
        why += "; the nominal route cannot be sailed in the navigable area at the turning radius and margin"
    return why


def _route_track(problem: PlanningProblem, reaction: Curves) -> Curves | None:
    """The nominal route as the own ship would sail it: the reaction straight, then the route's corners
    filleted at its turning radius (None when they cannot be)."""
    own, root = problem.own_ship, root_of(reaction)
    route = fillet_track(root.position, root.course, _route_points(problem), own.turning_radius)
    return None if route is None else Curves.joined([reaction, route])


ROUTE_SAMPLE_M = 20.0  # the nominal route sampled this densely for the stand-on watch


def _escalated_on_route(problem: PlanningProblem, validator: MotionValidator, assessments: list[Assessment],
                        horizon_s: float, reaction: Curves) -> list[Assessment] | None:  # fmt: skip
    """Rule 17(a)(ii) along the route the own ship stands on: the assessments with STAND_ON_MAY_ACT for
    each stand-on target whose (grown) zone that route enters within `horizon_s`, or None when none
    does. (`colregs.assess` judges the same on the own ship's course; a route bends.)"""
    standing = [i for i, a in enumerate(assessments) if a.encounter in STAND_ON]
    track = _route_track(problem, reaction) if standing else None
    if track is None:
        return None
    motions = validator.motion.sampled(track)
    starts = np.concatenate([[0.0], np.cumsum(track.length)[:-1]])
    along = (motions.arc_length + starts[:, None]).reshape(-1)
    points = motions.points.reshape(-1, 2)
    at = np.arange(0.0, min(along[-1], horizon_s * problem.own_ship.speed), ROUTE_SAMPLE_M)
    sampled = np.column_stack([np.interp(at, along, points[:, k]) for k in range(2)])
    body = validator.target_set.body_points(sampled, at / problem.own_ship.speed)
    entered = points_in_domains(body, validator.semi_axes).any(axis=1)
    acting = [i for i in standing if entered[i]]
    if not acting:
        return None
    return [dataclasses.replace(a, encounter=Encounter.STAND_ON_MAY_ACT) if i in acting else a
            for i, a in enumerate(assessments)]  # fmt: skip
