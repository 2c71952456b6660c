"""Plan one encounter: validate, assess the targets (CPA/TCPA, COLREGs), search, make waypoints.

`plan(problem, params) -> PlanResult` is the whole offline and online use: `garrt plan` and the
planner node both call it. The statuses are the garrt_msgs/WaypointSequence constants.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from garrt_enc.navigable_area import NavigableArea
from garrt_planner.encounter.colregs import (
    GIVE_WAY,
    Assessment,
    ColregsParameters,
    Encounter,
    assess,
    side_rules,
)
from garrt_planner.encounter.kinematics import OwnShip, Vessel
from garrt_planner.encounter.target_domain import points_in_domains
from garrt_planner.planning.waypoints import Waypoint, make_waypoints, shorten
from garrt_planner.search.motion_validator import Feasibility
from garrt_planner.search.objective import DensityField, PathCost
from garrt_planner.search.rrt_star import RRTStar, SearchParameters, SearchResult


class Status(IntEnum):
    """garrt_msgs/WaypointSequence status constants."""

    SUCCESS = 0
    NO_RISK = 1
    NO_PATH = 2
    START_NOT_NAVIGABLE = 3
    GOAL_NOT_NAVIGABLE = 4
    NO_CHART = 5
    TIMEOUT = 6
    INVALID_INPUT = 7
    STAND_ON = 8


SAMPLERS = ("triangulation", "rejection")
DEFAULT_DOMAIN_MARGIN_M = 50.0
SHORTENING_SHARE = 0.05  # the last part of the time budget, kept for shortening the path


@dataclass(frozen=True)
class PlannerParameters:
    w1: float = 1.0
    w2: float = 1.0
    search: SearchParameters = SearchParameters()
    colregs: ColregsParameters = ColregsParameters()
    sampler: str = "triangulation"  # or "rejection", the paper's baseline
    shortcut: bool = True  # line-of-sight shortening of the tree path
    # A track controller rounds each turn inside its corner and lags on a new leg (tens of metres
    # for turning radii of a few hundred metres): plans keep this much more than the comfort zone.
    domain_margin_m: float = DEFAULT_DOMAIN_MARGIN_M


@dataclass
class PlanningProblem:
    area: NavigableArea
    own_ship: OwnShip  # position at t = 0, course, speed, length, draught, turning radius
    goal: tuple[float, float]  # (east, north) m
    targets: list[Vessel] = field(default_factory=list)
    density: DensityField | None = None
    nominal_route: list[tuple[float, float]] | None = None  # (east, north) points, used for NO_RISK/STAND_ON
    plan_without_risk: bool = False  # search a route even when no target is at risk
    held_encounters: dict[int, Encounter] = field(default_factory=dict)  # by MMSI: see colregs.assess
    # The targets already assessed (one per target, in order), so a caller that decided to plan on
    # an assessment plans on that same one; None: plan() assesses them.
    assessments: list[Assessment] | None = None


@dataclass
class PlanResult:
    status: Status
    message: str
    assessments: list[Assessment] = field(default_factory=list)
    encounter: Encounter = Encounter.NONE  # the most urgent give-way encounter
    target_mmsi: int = 0
    waypoints: list[Waypoint] = field(default_factory=list)
    points: np.ndarray | None = None  # (k, 2) [east, north] of the waypoints
    tree_path: np.ndarray | None = None  # the search's path before shortening
    cost: float = math.nan
    length_m: float = math.nan
    iterations: int = 0
    planning_time_s: float = 0.0
    first_solution_s: float | None = None
    trace: list[tuple[float, float]] = field(default_factory=list)
    density_used: bool = False
    search: SearchResult | None = None


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def validate(problem: PlanningProblem) -> str | None:
    """Why the problem cannot be planned as given (NaN, negative speed, ...), or None."""
    own = problem.own_ship
    if not _finite(own.east, own.north, own.course, own.speed, own.length, own.turning_radius):
        return "own ship state has a NaN or infinite field"
    if own.speed <= 0.0 or own.length <= 0.0 or own.turning_radius < 0.0:
        return f"own ship needs speed > 0, length > 0, turning radius >= 0 (got {own.speed}, {own.length}, {own.turning_radius})"
    if not _finite(*problem.goal):
        return "goal has a NaN or infinite coordinate"
    for t in problem.targets:
        if not _finite(t.east, t.north, t.course, t.speed, t.length) or t.speed < 0.0 or t.length <= 0.0:
            return f"target {t.mmsi} needs finite fields, speed >= 0 and length > 0"
    return None


def _route_points(problem: PlanningProblem) -> np.ndarray:
    """Own position, then the nominal route from its vertex nearest the own ship, then the goal."""
    start = np.array([problem.own_ship.east, problem.own_ship.north])
    goal = np.asarray(problem.goal, float)
    route = np.asarray(problem.nominal_route or [], float).reshape(-1, 2)
    if len(route):
        route = route[int(np.linalg.norm(route - start, axis=1).argmin()) + 1 :]
    points = np.vstack([start, route, goal])
    keep = np.concatenate([[True], np.linalg.norm(np.diff(points, axis=0), axis=1) > 1e-6])
    return points[keep]


def _result_with_points(
    result: PlanResult, problem: PlanningProblem, points: np.ndarray, cost: PathCost
) -> None:
    own = problem.own_ship
    result.points = points
    result.waypoints = make_waypoints(points, problem.area.frame, own.course, own.turning_radius, own.length)
    result.length_m = float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
    result.cost = cost.path_cost(points)


def plan(
    problem: PlanningProblem,
    params: PlannerParameters = PlannerParameters(),
    stop: Callable[[int, float], bool] | None = None,
) -> PlanResult:
    """Plan an evasive path (or say why there is none); planning_time_s is the wall time of it all.

    `stop(iterations, best cost)` is asked during the search, where its deadline is: True ends it."""
    start = time.perf_counter()
    budget = params.search.time_budget_s
    # Set-up and search end before the last SHORTENING_SHARE of the budget, shortening at the budget:
    # only the final checks run past it.
    deadlines = (start + budget * (1.0 - SHORTENING_SHARE), start + budget) if budget else (None, None)
    result = _plan(problem, params, *deadlines, stop)
    if not result.density_used and result.status != Status.INVALID_INPUT:
        reason = "no density" if problem.density is None else "w1 = 0"
        result.message += f" ({reason}: w1 has no effect, cost = w2 * length)"
    result.planning_time_s = time.perf_counter() - start
    return result


def _plan(
    problem: PlanningProblem,
    params: PlannerParameters,
    search_deadline: float | None,
    shortening_deadline: float | None,
    stop: Callable[[int, float], bool] | None = None,
) -> PlanResult:
    if params.sampler not in SAMPLERS:
        raise ValueError(f"unknown sampler {params.sampler!r}, expected one of {SAMPLERS}")
    problem_error = validate(problem)
    if problem_error:
        return PlanResult(Status.INVALID_INPUT, problem_error)
    cost = PathCost(params.w1, params.w2, problem.density)
    own, area = problem.own_ship, problem.area
    assessments = problem.assessments
    if assessments is None:
        assessments = assess(own, problem.targets, params.colregs, problem.held_encounters)
    elif [a.target for a in assessments] != list(problem.targets):
        return PlanResult(Status.INVALID_INPUT, "the assessments given are not of the problem's targets")
    result = PlanResult(Status.SUCCESS, "", assessments, density_used=cost.uses_density)
    if area.draught_m < own.draught:
        result.status = Status.NO_CHART
        result.message = (
            f"the navigable area was made for a draught of {area.draught_m:g} m, the own ship's is "
            f"{own.draught:g} m: no chart for this ship"
        )
        return result
    if not area.contains(own.east, own.north):
        result.status, result.message = (
            Status.START_NOT_NAVIGABLE,
            "own ship position is outside the navigable area",
        )
        return result
    if not area.contains(*problem.goal):
        result.status, result.message = Status.GOAL_NOT_NAVIGABLE, "goal is outside the navigable area"
        return result
    if not area.connected((own.east, own.north), problem.goal):
        result.status = Status.NO_PATH
        result.message = "the goal lies in water not connected to the own ship's position (for this draught)"
        return result

    give_way = sorted((a for a in assessments if a.encounter in GIVE_WAY), key=lambda a: a.tcpa_s)
    at_risk = [a for a in assessments if a.at_risk]
    feasibility = Feasibility(area, own, list(problem.targets), side_rules(assessments))
    start_body = feasibility.target_set.body_points(np.array([[own.east, own.north]]), np.zeros(1))
    inside = np.flatnonzero(points_in_domains(start_body, feasibility.semi_axes)[:, 0])
    margined = Feasibility(area, own, list(problem.targets), feasibility.side_rules, params.domain_margin_m)
    if not points_in_domains(start_body, margined.semi_axes).any():
        feasibility = margined  # else the own ship is already within the margin: plan without it
    # No search can start inside a domain, and standing on inside an at-risk target's is no answer.
    blocking = [i for i in inside if give_way or problem.plan_without_risk or assessments[i].at_risk]
    if blocking:
        first = assessments[blocking[0]]
        result.status, result.encounter, result.target_mmsi = (
            Status.NO_PATH,
            first.encounter,
            first.target.mmsi,
        )
        result.message = f"own ship is already inside the comfort zone of target {first.target.mmsi}"
        return result
    if not give_way:
        if at_risk:
            status, why = Status.STAND_ON, "own ship is the stand-on vessel: keep course and speed"
            result.encounter, result.target_mmsi = at_risk[0].encounter, at_risk[0].target.mmsi
        else:
            status, why = Status.NO_RISK, "no target poses a risk"
        route = _route_points(problem)
        route_in_water = bool(area.covers_segments(route[:-1], route[1:]).all())
        if route_in_water and (not problem.plan_without_risk or status == Status.STAND_ON):
            result.status, result.message = status, why + ": the waypoints are the nominal route"
            _result_with_points(result, problem, route, cost)
            return result
        if not route_in_water:  # never hand out a route across land or shallow water: search one
            why += "; the nominal route leaves the navigable area"
        result.status = status
    else:
        result.encounter, result.target_mmsi = give_way[0].encounter, give_way[0].target.mmsi

    sampler = area.triangulation_sampler() if params.sampler == "triangulation" else area.rejection_sampler()
    search = RRTStar(feasibility, cost, sampler, problem.goal, params.search).run(search_deadline, stop)
    result.search, result.iterations = search, search.iterations
    result.first_solution_s, result.trace = search.first_solution_s, search.trace
    if search.path is None:
        result.status = Status.NO_PATH
        result.message = (
            f"no feasible path found in {search.iterations} iterations ({search.planning_time_s:.2f} s)"
        )
        return result
    result.tree_path = search.path
    points = shorten(search.path, feasibility, cost, shortening_deadline) if params.shortcut else search.path
    if not feasibility.path(points):
        raise RuntimeError("internal error: the planned path breaks a constraint it was planned under")
    _result_with_points(result, problem, points, cost)
    rules = ", ".join(f"{a.target.mmsi} {a.encounter.name}" for a in give_way) or "none"
    result.message = (
        f"path of {result.length_m:.0f} m, {len(points)} waypoints; give way to: {rules}"
        if result.status == Status.SUCCESS
        else f"{why}: planned route of {result.length_m:.0f} m"
    )
    return result
