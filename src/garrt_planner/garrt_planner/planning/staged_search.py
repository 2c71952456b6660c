"""The search of one problem in stages: what a master prefers is asked first, and given up only where
the water does not allow it.

`StagedSearch.into` runs the RRT* search from the end of the reaction straight and fills the plan's
result: a first try asks for the preferred passing distance, a readily apparent first alteration and,
where the rules leave the side free, the side a master takes; the later stages ask for less, down to
the comfort zones alone. The track handed out is the reaction straight and the tree path, shortened,
checked whole under the constraints it was found under.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from garrt_enc.mesh.sampling import Sampler
from garrt_planner.encounter.colregs import SideRule
from garrt_planner.planning.problem import PlannerParameters, PlanningProblem, PlanResult, Status
from garrt_planner.planning.setup import alteration_guides, mesh_guides, root_of, search_sampler
from garrt_planner.planning.waypoints import make_waypoints
from garrt_planner.search.motion_validator import MotionValidator
from garrt_planner.search.objective import Objective
from garrt_planner.search.rrt_star import RRTStar
from garrt_planner.search.search_types import Root, SearchResult, TreePath
from garrt_planner.search.shortcut import path_cost, shorten
from garrt_planner.search.steering import Curves

# Where the water does not allow them, the preferences give way in stages. A first try, in a tree of its
# own, asks for the preferred passing distance and a readily apparent first alteration; without a path
# after FIRST_TRY_SHARE of the iterations or time, the search starts afresh asking for half the
# distance, and from RELAXED_SHARE on (in the same tree: it stays valid) for the comfort zones alone.
# Where the rules leave the passing side free, the side a master prefers is asked of all of these,
# and dropped only from SIDE_FREE_SHARE on.
FIRST_TRY_SHARE = 0.15
RELAXED_SHARE = 0.3
SIDE_FREE_SHARE = 0.6


def with_track(result: PlanResult, problem: PlanningProblem, track: Curves, validator: MotionValidator,
                objective: Objective) -> None:  # fmt: skip
    """Fill the result with a track: its waypoints, length and cost."""
    result.track = track
    result.waypoints = make_waypoints(track, problem.area.frame)
    result.length_m = float(track.length.sum())
    result.cost = path_cost(track, validator, objective)


@dataclass
class StagedSearch:
    """The RRT* search of one problem, from the end of the reaction straight, and its track."""

    problem: PlanningProblem
    params: PlannerParameters
    validator: MotionValidator
    objective: Objective
    reaction: Curves  # the reaction straight the track begins with
    preferred_passing: list[SideRule] | None  # asked of the tries before the last relaxation (rules 13, 18)
    sampler: Sampler | None
    started_at: float
    stop: Callable[[int, float], bool] | None

    def into(self, result: PlanResult, search_deadline: float | None, shortening_deadline: float | None,
             describe: Callable[[PlanResult], str]) -> PlanResult:  # fmt: skip
        """Search, and fill `result` with the track and describe(result), or say why there is none."""
        problem, validator, objective, reaction = self.problem, self.validator, self.objective, self.reaction
        if not validator.track_valid(reaction):
            result.status = Status.NO_PATH
            result.message = (f"a turn of the plan takes effect only {problem.own_ship.reaction_distance:.0f} m "
                              "ahead: too late to keep clear of the targets' comfort zones and passing sides")  # fmt: skip
            return result
        search, validator, result.preferred_cpa_m = self._run(reaction, search_deadline)
        result.search, result.iterations = search, search.iterations
        result.first_solution_s, result.trace = search.first_solution_s, search.trace
        if search.path is None:
            result.status = Status.NO_PATH
            result.message = (
                f"no feasible path found in {search.iterations} iterations ({search.planning_time_s:.2f} s)"
            )
            return result
        track = _shortened(search.path, reaction, validator, objective, self.params, shortening_deadline)
        with_track(result, problem, track, validator, objective)
        result.tree_path = search.path.positions
        result.message = describe(result)
        return result

    def _run(self, reaction: Curves, deadline: float | None) -> tuple[SearchResult, MotionValidator, float]:
        """The search, the validator its path was found under, and the preferred CPA that one keeps."""
        params, validator = self.params, self.validator
        root = root_of(reaction)
        preferred, min_alteration = params.preferred_cpa_m, math.radians(params.min_alteration_deg)
        if not validator.targets or not (preferred > 0.0 or min_alteration > 0.0):
            return self._search(root, validator, deadline), validator, 0.0
        first = self._side_preferred(
            with_preferences(validator, reaction, preferred, min_alteration), reaction
        )
        tried = self._search(root, first, deadline, give_up_at=FIRST_TRY_SHARE)
        if tried.path is not None:
            return tried, first, preferred
        levels = self._relaxation_levels(reaction)
        relaxations = list(levels[1:])
        found = self._search(root, levels[0][1], deadline, tried, relaxations=relaxations)
        kept = 0.5 * preferred if found.relaxed == 0 and preferred > 0.0 else 0.0
        return found, levels[found.relaxed][1], kept

    def _relaxation_levels(self, reaction: Curves) -> list[tuple[float, MotionValidator]]:
        """The search's levels after the first try, each (from what share of the budget on, validator):
        half the preferred distance, then the comfort zones alone (from RELAXED_SHARE on); where the
        rules leave the passing side free, the zones with the side preferred come before the zones
        alone (from SIDE_FREE_SHARE on)."""
        validator, preferred = self.validator, self.params.preferred_cpa_m
        side = self._side_preferred(validator, reaction)
        sided = side is not validator
        if preferred <= 0.0:
            return [(0.0, side), (SIDE_FREE_SHARE, validator)] if sided else [(0.0, validator)]
        half = self._side_preferred(with_preferences(validator, reaction, 0.5 * preferred, 0.0), reaction)
        if sided:
            return [(0.0, half), (RELAXED_SHARE, side), (SIDE_FREE_SHARE, validator)]
        return [(0.0, half), (RELAXED_SHARE, validator)]

    def _side_preferred(self, validator: MotionValidator, reaction: Curves) -> MotionValidator:
        """The validator asking also for the passing a master prefers where the rules leave the side
        free (the tries that ask for more than the comfort zones; the last relaxation drops it too).
        A preferred side the reaction straight already breaks is not asked: what the ship cannot keep
        now is not asked of it."""
        if self.preferred_passing is None:
            return validator
        kept = [rule for rule in self.preferred_passing
                if dataclasses.replace(validator, side_rules=[*validator.side_rules, rule]).track_valid(reaction)]  # fmt: skip
        return dataclasses.replace(validator, starboard_first=True, side_rules=[*validator.side_rules, *kept])

    def _search(self, root: Root, validator: MotionValidator, deadline: float | None,
                before: SearchResult | None = None, give_up_at: float | None = None,
                relaxations: Sequence[tuple[float, MotionValidator]] = ()) -> SearchResult:  # fmt: skip
        """One RRT* search under `validator`, with the iterations a search `before` it left;
        `give_up_at`: the share of the iterations or time after which it stops while it has no path."""
        problem, params, objective = self.problem, self.params, self.objective
        search, done = params.search, before.iterations if before is not None else 0
        if done and search.max_iterations:
            search = dataclasses.replace(search, max_iterations=search.max_iterations - done)
        sampler = search_sampler(problem, params, validator, objective, self.sampler)
        tree = RRTStar(validator, objective, sampler, problem.goal, search, root)
        guides = mesh_guides(problem, validator, objective, root, deadline) if params.guide else []
        guides += alteration_guides(problem, validator, root)
        reaction_cost = path_cost(self.reaction, validator, objective)
        stop = _whole_track_stop(self.stop, reaction_cost, done)
        if give_up_at is not None:
            stop = _unfound_stop(stop, give_up_at, search.max_iterations, self.started_at, deadline)
        found = tree.run(deadline, guides, self.started_at, stop, relaxations)
        return dataclasses.replace(found, iterations=found.iterations + done)


def _unfound_stop(stop: Callable[[int, float], bool] | None, share: float, max_iterations: int | None,
                  started_at: float, deadline: float | None) -> Callable[[int, float], bool]:  # fmt: skip
    """`stop`, and also True while no path is found once `share` of the iterations or time is spent."""
    span = (deadline - started_at) if deadline is not None else math.inf

    def stopped(iterations: int, best: float) -> bool:
        spent = max(
            iterations / max_iterations if max_iterations else 0.0, (time.perf_counter() - started_at) / span
        )
        return (math.isinf(best) and spent >= share) or (stop is not None and stop(iterations, best))

    return stopped


def with_preferences(validator: MotionValidator, reaction: Curves, preferred_cpa_m: float,
                      min_alteration_rad: float) -> MotionValidator:  # fmt: skip
    """The validator asking also for the preferred passing distance and the first alteration. The
    distance is asked only of the targets the reaction straight keeps it from (checked as the search
    checks every motion): what the ship cannot keep now is not asked of it. Only the targets that can
    come within reach of the reaction straight are tried one by one (a harbour has dozens in view)."""
    preferred = np.full(len(validator.targets), preferred_cpa_m)
    if not dataclasses.replace(validator, preferred_cpa_m=preferred).track_valid(reaction):
        for j in np.flatnonzero(_within_reach(validator, reaction, preferred_cpa_m)):
            alone = np.where(np.arange(len(preferred)) == j, preferred_cpa_m, 0.0)
            preferred[j] = preferred_cpa_m * dataclasses.replace(
                validator, preferred_cpa_m=alone
            ).track_valid(reaction)
    return dataclasses.replace(validator, preferred_cpa_m=preferred, min_alteration_rad=min_alteration_rad)


def _within_reach(validator: MotionValidator, reaction: Curves, preferred_cpa_m: float) -> np.ndarray:
    """True for each target whose zone, held to at least the preferred distance, the ship can reach
    along the reaction straight: nearer than its length, the target's run meanwhile and the zone's
    largest semi-axis."""
    targets, length = validator.target_set, float(reaction.length.sum())
    run = np.linalg.norm(targets.velocity, axis=1) * length / validator.speed
    reach = length + run + np.maximum(validator.semi_axes.max(axis=1), preferred_cpa_m)
    return np.linalg.norm(targets.position - validator.own_ship.position, axis=1) <= reach


def _whole_track_stop(stop: Callable[[int, float], bool] | None, reaction_cost: float,
                      done: int = 0) -> Callable[[int, float], bool] | None:  # fmt: skip
    """`stop` asked with the best cost of the whole track (the tree's starts after the reaction straight)
    and the iterations of the whole plan (`done` by searches before this one)."""
    return None if stop is None else (lambda iterations, best: stop(iterations + done, best + reaction_cost))


def _shortened(path: TreePath, reaction: Curves, validator: MotionValidator, objective: Objective,
               params: PlannerParameters, deadline: float | None) -> Curves:  # fmt: skip
    """The whole track: the reaction straight, then the tree path, shortened."""
    shortened = shorten(path, validator, objective, deadline) if params.shortcut else path
    track = Curves.joined([reaction, shortened.curves])
    if not validator.track_valid(track):
        raise RuntimeError("internal error: the planned track breaks a constraint it was planned under")
    return track
