"""One plan's set-up, as OMPL's SimpleSetup gathers a problem's space, validity checker and sampler:
the only place that builds a motion validator (the water, the comfort zones grown by the swept hull,
the passing sides), the reaction straight every track begins with, and the search's samplers and
guide paths."""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from garrt_enc.area.navigable_area import NavigableArea
from garrt_enc.mesh.sampling import Sampler
from garrt_planner.encounter.colregs import (
    Assessment,
    SideRule,
    acted_on,
    side_rules,
    starboard_first,
)
from garrt_planner.encounter.kinematics import OwnShip, Vessel, cpa_tcpa
from garrt_planner.encounter.target_domain import grown_semi_axes, points_in_domains, semi_axes_of
from garrt_planner.planning.problem import PlannerParameters, PlanningProblem
from garrt_planner.search.cache import IdentityCache
from garrt_planner.search.guide import MESH_EDGE_M, guide, shortest_guide, window
from garrt_planner.search.motion_validator import MotionValidator
from garrt_planner.search.objective import Objective
from garrt_planner.search.samplers import SAMPLERS, DensitySampler, InformedSampler
from garrt_planner.search.search_types import Root
from garrt_planner.search.steering import Curves, turn_then_straight


def motion_validator(area: NavigableArea, own: OwnShip, targets: list[Vessel] | None = None,
                     rules: list[SideRule] | None = None, cross_track_allowance_m: float | None = None,
                     starboard_first_alteration: bool = False) -> MotionValidator:  # fmt: skip
    """The motion validator of an own ship in the water and among the targets, with their passing
    sides: every check of a motion, a track or a point of water is made by one built here."""
    return MotionValidator(area, own, targets or [], rules or [], cross_track_allowance_m,
                           starboard_first=starboard_first_alteration)  # fmt: skip


def water_check(area: NavigableArea, own: OwnShip, cross_track_allowance_m: float | None) -> Callable[[float, float], bool]:  # fmt: skip
    """Whether a point (east, north) is water the own ship may be at: in the area, its track margin
    (half the beam and the cross-track allowance) from unsafe water."""
    return motion_validator(area, own, cross_track_allowance_m=cross_track_allowance_m).point_clear


def reaction_straight(own: OwnShip) -> Curves:
    """The first part of every track: on the current course for the reaction distance (a turn of the
    plan takes effect only there: the plan's latency, then the yaw lag)."""
    ahead = own.position + own.reaction_distance * np.array([np.sin(own.course), np.cos(own.course)])
    return turn_then_straight(own.position, np.array([own.course]), ahead, own.turning_radius)


def root_of(reaction: Curves) -> Root:
    return Root(reaction.end()[0], float(reaction.end_course[0]), float(reaction.length[0]))


def plan_validator(problem: PlanningProblem, params: PlannerParameters, assessments: list[Assessment]) -> tuple[MotionValidator, np.ndarray]:  # fmt: skip
    """The problem's validator, and the indices of the targets whose comfort zone the own ship is in now.

    Each comfort zone is grown by the swept hull (the track's water margin) and the domain margin. For a
    target whose grown zone the own ship is already in, the domain margin is dropped until the ship is
    out of it, and the hull too when the hull already reaches into the zone: what the ship cannot keep
    now is not asked of it, and once it is out the whole margin holds again."""
    own, rules = problem.own_ship, side_rules(assessments, params.colregs)
    targets = [a.target for a in assessments]  # as predicted: lying still when not under way
    validator = motion_validator(problem.area, own, targets, rules, params.cross_track_allowance_m,
                                 starboard_first(assessments))  # fmt: skip
    bare = semi_axes_of(validator.target_set)
    start_body = validator.target_set.body_points(np.array([[own.east, own.north]]), np.zeros(1))
    hull, margin = validator.water_margin_m, params.domain_margin_m
    band = np.full(len(targets), hull + margin)
    for less in (hull, 0.0):  # the start inside the grown zone: grow it less until the ship is out
        band = np.where(points_in_domains(start_body, grown_semi_axes(bare, band))[:, 0], less, band)
    validator.set_zone_growth(hull + margin, band)
    validator.first_alteration_range_m = first_alteration_range(own, assessments)
    return validator, np.flatnonzero(points_in_domains(start_body, bare)[:, 0])


def first_alteration_range(own: OwnShip, assessments: list[Assessment]) -> float:
    """How far along the own track the first-alteration rules hold: to the closest approach of the
    last target the own ship acts on."""
    acted = acted_on(assessments)
    return own.speed * max(a.tcpa_s for a in acted) if acted else math.inf


def mesh_guides(
    problem: PlanningProblem,
    validator: MotionValidator,
    objective: Objective,
    root: Root,
    deadline: float | None,
) -> list:
    """Makers of the search's guide paths from the root to the goal, tried in turn: the cheapest path
    under the objective, then (if the ship could not sail that one) the shortest. Each is found in
    the mesh of the window around root and goal, else (the water joining them winds out of the
    window, as a river does) in the mesh of the whole area, when that is kept already or can be
    made before the deadline (`_whole_mesh_in_time`)."""
    goal, area, margin = np.asarray(problem.goal, float), problem.area, validator.water_margin_m

    def through_mesh(find: Callable) -> Callable[[], np.ndarray | None]:
        def make() -> np.ndarray | None:
            bounds = window(root.position, goal)
            made_at = None if area.has_navigation_mesh(margin, MESH_EDGE_M, bounds) else time.perf_counter()
            mesh = area.navigation_mesh(margin, MESH_EDGE_M, bounds)
            found = find(mesh, root.position, goal, objective)
            if found is None and _whole_mesh_in_time(area, margin, mesh, made_at, deadline):
                found = find(area.navigation_mesh(margin, MESH_EDGE_M, None), root.position, goal, objective)
            return None if found is None else found.points

        return make

    return (
        [through_mesh(guide), through_mesh(shortest_guide)]
        if objective.uses_density
        else [through_mesh(guide)]
    )


def _whole_mesh_in_time(
    area: NavigableArea, margin_m: float, window_mesh, window_made_at: float | None, deadline: float | None
) -> bool:
    """Whether the whole area's mesh may be made now: without a deadline, when it is kept already, or
    when its time, estimated from the window's (just made, from `window_made_at`) scaled by the whole
    water's area over the window's, ends before the deadline. A window mesh kept from before gives no
    time to scale: the whole mesh is then not made under a deadline (the search samples on)."""
    if deadline is None or area.has_navigation_mesh(margin_m, MESH_EDGE_M, None):
        return True
    if window_made_at is None:
        return False
    now = time.perf_counter()
    share = area.geometry.area / max(window_mesh.water.area, 1.0)
    return now + (now - window_made_at) * share < deadline


# The alterations a master would try first, as guide paths (degrees off the own course).
ALTERATION_GUIDES_DEG = (30.0, 45.0, 60.0, 90.0)


def alteration_guides(problem: PlanningProblem, validator: MotionValidator, root: Root) -> list:
    """Guide paths of plain manoeuvres: alter course by one of ALTERATION_GUIDES_DEG (to starboard, and
    to port where the rules allow), run parallel to the own course until past the most urgent target,
    then make for the goal. The RRT*'s own samples seldom make such a turn from the own track when the
    steering step is short beside the turning radius."""
    own, goal = validator.own_ship, np.asarray(problem.goal, float)
    approaches = [cpa_tcpa(own, t) for t in validator.targets]
    ahead_in_time = [j for j, (_, tcpa) in enumerate(approaches) if tcpa > 0.0]
    if not ahead_in_time:
        return []
    urgent = min(ahead_in_time, key=lambda j: approaches[j][1])
    zone = float(validator.semi_axes[urgent].max())
    lateral = zone + validator.water_margin_m
    forward = np.array([math.sin(root.course), math.cos(root.course)])
    # along the own course from the own ship: past the target's closest approach, not past the goal
    past = min(own.speed * approaches[urgent][1] + 2.0 * zone, float((goal - own.position) @ forward))
    sides = (1.0,) if validator.starboard_first else (1.0, -1.0)
    guides = []
    for angle in np.radians(ALTERATION_GUIDES_DEG):
        for side in sides:
            turn = root.course + side * angle
            altered = root.position + lateral / math.sin(angle) * np.array([math.sin(turn), math.cos(turn)])
            run = max(0.0, past - float((altered - own.position) @ forward))
            polyline = np.array([root.position, altered, altered + run * forward, goal])
            guides.append(lambda polyline=polyline: polyline)
    return guides


_DENSITY_SAMPLERS = IdentityCache()  # per density grid and water


def search_sampler(problem: PlanningProblem, params: PlannerParameters, validator: MotionValidator,
             objective: Objective, uniform: Sampler | None) -> InformedSampler:  # fmt: skip
    """The search's sampler: uniform over the water, mixed with density samples when F is in the cost."""
    uniform = uniform or SAMPLERS[params.sampler](problem.area)
    if not (objective.uses_density and params.density_share > 0.0):
        return InformedSampler(uniform, problem.area)
    dense = _DENSITY_SAMPLERS.get((problem.density, validator.water), None,
                                  lambda: DensitySampler.over(problem.density, validator.water))  # fmt: skip
    return InformedSampler(uniform, problem.area, dense, params.density_share)
