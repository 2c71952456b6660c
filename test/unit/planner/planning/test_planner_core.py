"""The grounding-aware RRT* on small synthetic waters: paths, optimality, determinism, cost, statuses."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import shapely
from planner_fixtures import (
    FRAME,
    assert_verified,
    channel_area,
    lane_density,
    own_ship,
    params,
    problem,
    target,
)
from scipy.integrate import quad

from garrt_enc.area.navigable_area import NavigableArea
from garrt_planner.planning.planner import plan
from garrt_planner.planning.problem import CHARTED_DEPTHS_ONLY, Status
from garrt_planner.search.exact_shortest_path import shortest_path
from garrt_planner.search.motion_validator import (
    CHORD_ERROR_M,
    MotionValidator,
    default_cross_track_allowance,
)
from garrt_planner.search.objective import grounding_aware_objective
from garrt_planner.search.shortcut import path_cost
from garrt_planner.search.steering import Curves


def _margin(own) -> float:
    """How far the planner keeps its track from unsafe water, from its documented terms."""
    return 0.5 * own.beam + default_cross_track_allowance(own) + CHORD_ERROR_M


@pytest.fixture(scope="module")
def area():
    return channel_area()


def test_path_around_an_island_is_verified_and_near_the_exact_optimum(area):
    prob = problem(area, own_ship(turning_radius=0.0), (1000.0, 11500.0))
    result = plan(prob, params(iterations=6000, w1=0.0))
    assert result.status == Status.NO_RISK
    assert_verified(prob, result)
    # the shortest path through the water at the track's margin (no turning limit)
    water = area.geometry.buffer(-_margin(prob.own_ship))
    optimum, _ = shortest_path(water, prob.own_ship.position, np.array(prob.goal))
    assert optimum <= result.length_m <= 1.02 * optimum
    assert result.first_solution_s is not None and result.first_solution_s < 0.5
    assert [c for _, c in result.trace] == sorted((c for _, c in result.trace), reverse=True)


def test_without_density_the_plan_says_w1_has_no_effect(area):
    result = plan(problem(area, own_ship(), (1000.0, 11500.0)), params(iterations=500))
    assert not result.density_used
    assert "w1 has no effect" in result.message
    assert result.cost == pytest.approx(result.length_m)


def test_same_seed_and_iteration_cap_give_the_same_plan(area):
    prob = problem(area, own_ship(), (1000.0, 11500.0), [target(1000.0, 9000.0, 180.0, 10.0)])
    a, b = plan(prob, params(iterations=1500, seed=7)), plan(prob, params(iterations=1500, seed=7))
    c = plan(prob, params(iterations=1500, seed=8))
    assert np.array_equal(a.tree_path, b.tree_path) and a.cost == b.cost and a.iterations == b.iterations
    assert np.array_equal(a.search.tree_positions, b.search.tree_positions)
    # another seed samples another tree (its path may still be the guide's)
    assert not np.array_equal(a.search.tree_positions, c.search.tree_positions)


def test_density_pulls_the_path_into_the_lane():
    area = channel_area(width=3000.0, island=False)
    density = lane_density(area, lane_east=2400.0)
    prob = problem(area, own_ship(east=1500.0), (1500.0, 11500.0), density=density)
    weighted = plan(prob, params(iterations=8000, w1=1.0, w2=0.2))
    shortest = plan(prob, params(iterations=4000, w1=0.0))
    assert weighted.density_used
    assert_verified(prob, weighted)
    lane_distance = np.abs(weighted.points[1:-1, 0] - 2400.0)
    assert lane_distance.size and lane_distance.min() < 300.0
    assert shortest.length_m < weighted.length_m
    objective, validator = grounding_aware_objective(1.0, 0.2, density), MotionValidator(area, prob.own_ship)
    assert path_cost(weighted.track, validator, objective) < path_cost(shortest.track, validator, objective)


def test_cost_is_w1_times_the_integral_of_one_minus_f_plus_w2_times_the_length():
    """Against the integral of the lane's own formula, F = exp(-(e - lane)^2 / (2 sigma^2)), by quad,
    along a track written out here: from (100, 100) heading north, a 90-degree turn to starboard of
    radius 500 m (centre 500 m east of the start), then 1,000 m straight east across the lane."""
    area = channel_area(island=False)
    lane, sigma, w1, w2, radius = 500.0, 150.0, 2.0, 0.5, 500.0
    objective = grounding_aware_objective(w1, w2, lane_density(area, lane, sigma))
    track = Curves(np.array([[100.0, 100.0]]), np.array([0.0]), np.array([[1.0, math.pi / 2, 1000.0, 1.0, 0.0]]),
                   radius)  # fmt: skip

    def discomfort(east: float) -> float:
        return 1.0 - math.exp(-0.5 * ((east - lane) / sigma) ** 2)

    centre_east = 100.0 + radius
    turn = (
        quad(lambda a: discomfort(centre_east - radius * math.cos(a)), 0.0, math.pi / 2, limit=200)[0]
        * radius
    )
    straight = quad(lambda e: discomfort(e), centre_east, centre_east + 1000.0, limit=200)[0]
    length = radius * math.pi / 2 + 1000.0
    expected = w1 * (turn + straight) + w2 * length
    cost = path_cost(track, MotionValidator(area, own_ship()), objective)
    # the grid samples the lane every 25 m and interpolates bilinearly: F within 0.4 % of its formula
    assert cost == pytest.approx(expected, rel=2e-3)
    assert cost < (w1 + w2) * length - 500.0


def test_cost_weights_are_checked():
    with pytest.raises(ValueError, match="w1"):
        grounding_aware_objective(float("nan"), 1.0, None)
    with pytest.raises(ValueError, match="both 0"):
        grounding_aware_objective(0.0, 0.0, None)


def test_sharp_initial_course_change_respects_the_turning_radius(area):
    own = own_ship(north=2000.0, east=1000.0, course_deg=90.0, turning_radius=400.0)  # beam on to the goal
    prob = problem(area, own, (1000.0, 11500.0))
    result = plan(prob, params(iterations=4000, w1=0.0))
    assert_verified(prob, result)  # includes: every leg >= the wheel-over distances at its ends


def test_rejection_sampler_plans_in_the_same_planner(area):
    prob = problem(area, own_ship(), (1000.0, 11500.0))
    base = params(iterations=1500, w1=0.0)
    result = plan(prob, type(base)(w1=0.0, w2=1.0, search=base.search, sampler="rejection"))
    assert_verified(prob, result)


@pytest.mark.parametrize(
    ("own", "goal", "status"),
    [
        (own_ship(east=300.0, north=5500.0), (1000.0, 11500.0), Status.START_NOT_NAVIGABLE),  # on the island
        (own_ship(), (-500.0, 11500.0), Status.GOAL_NOT_NAVIGABLE),  # outside the chart
        (own_ship(east=float("nan")), (1000.0, 11500.0), Status.INVALID_INPUT),
        (own_ship(speed_kn=0.0), (1000.0, 11500.0), Status.INVALID_INPUT),
    ],
)
def test_bad_input_gives_a_status(area, own, goal, status):
    result = plan(problem(area, own, goal), params(iterations=200))
    assert result.status == status and result.message and result.waypoints == []


def test_unreachable_goal_gives_no_path():
    import shapely
    from planner_fixtures import FRAME

    from garrt_enc.area.navigable_area import NavigableArea

    ponds = shapely.union_all([shapely.box(0, 0, 2000, 5000), shapely.box(0, 6000, 2000, 11000)])
    area = NavigableArea.from_geometry(ponds, FRAME, draught_m=9.0)
    result = plan(problem(area, own_ship(), (1000.0, 10000.0)), params(iterations=800))
    assert result.status == Status.NO_PATH and "not connected" in result.message
    assert result.iterations == 0  # known without a search


def test_a_goal_astern_in_a_channel_too_narrow_to_turn_gives_no_path():
    from planner_fixtures import channel_area

    narrow = channel_area(width=300.0, island=False)
    own = own_ship(east=150.0, north=6000.0, course_deg=0.0, turning_radius=1000.0)
    result = plan(problem(narrow, own, (150.0, 2000.0)), params(iterations=800))
    assert result.status == Status.NO_PATH and "no feasible path found in 800 iterations" in result.message


def test_target_on_top_of_own_ship_gives_no_path(area):
    prob = problem(area, own_ship(), (1000.0, 11500.0), [target(1000.0, 350.0, 180.0, 8.0)])
    result = plan(prob, params(iterations=200))
    assert result.status == Status.NO_PATH and "comfort zone" in result.message


def _search(area, own, goal, objective=None, **search_params):
    from garrt_planner.search.rrt_star import RRTStar
    from garrt_planner.search.samplers import InformedSampler
    from garrt_planner.search.search_types import SearchParameters

    objective = objective or grounding_aware_objective(0.0, 1.0, None)
    return RRTStar(MotionValidator(area, own), objective, InformedSampler(area.triangulation_sampler(), area),
                   goal, SearchParameters(**{"time_budget_s": None, **search_params}))  # fmt: skip


def test_best_parent_never_prunes_by_the_bound_of_an_invalid_motion():
    """Two candidate parents of a point: the root, whose straight to it is the cheapest but crosses an
    island, and a node 2 km north, dearer but clear. BestParent must take the second."""
    water = shapely.box(-2000, -1000, 2000, 5000).difference(shapely.box(200, 800, 600, 1200))
    area = NavigableArea.from_geometry(water, FRAME, draught_m=9.0)
    search = _search(area, own_ship(east=0.0, north=0.0, turning_radius=0.0), (0.0, 4000.0), max_iterations=1)
    north = search._insert_best(np.array([0.0, 2000.0]), np.array([0]))
    assert north == 1
    point = np.array([800.0, 2000.0])  # from the root at (0, 0) the straight crosses the island at north 1000
    assert math.hypot(*point) < 2000.0 + 800.0  # the root is the cheaper parent on length
    new = search._insert_best(point, np.array([0, north]))
    assert new == 2 and search.parent[new] == north
    assert search.node_cost[new] == pytest.approx(2800.0)


def test_nearest_and_near_queries_match_a_brute_force_scan(area):
    """NearestNode and Near (grid rings, and Near reusing NearestNode's block) against full scans."""
    search = _search(area, own_ship(turning_radius=0.0), (1000.0, 11500.0),
                     grounding_aware_objective(1.0, 1.0, lane_density(area, 1000.0)), max_iterations=2500, seed=3)  # fmt: skip
    search.run()
    assert search.n > 600  # well past the brute-force size, so the grid answers
    in_grid = np.array(sorted(i for cell in search.neighbours.grid.cells.values() for i in cell))
    rng = np.random.default_rng(5)
    for p in np.column_stack([rng.uniform(0.0, 2000.0, 300), rng.uniform(0.0, 12000.0, 300)]):
        d2 = ((search.pos[: search.n] - p) ** 2).sum(axis=1)
        if search.goal_index >= 0:
            d2[search.goal_index] = np.inf
        assert d2[search.neighbours.nearest(p, search.goal_index)] == d2.min()
        radius = search._radius()
        expected = in_grid[d2[in_grid] <= radius * radius]
        np.testing.assert_array_equal(
            np.sort(search.neighbours.near(p, radius)), expected
        )  # the reused block
        np.testing.assert_array_equal(
            np.sort(search.neighbours.near(p.copy(), radius)), expected
        )  # a new walk


def test_a_rewire_never_raises_a_nodes_cost_and_stored_costs_match_the_motions():
    """Every ReWire makes its node cheaper, and after the search each node's cost to come is its
    parent's plus the objective cost of its stored motion (a stale subtree update would break it)."""
    wide = channel_area(width=3000.0, island=False)
    objective = grounding_aware_objective(1.0, 1.0, lane_density(wide, 2400.0))
    search = _search(wide, own_ship(east=1500.0, turning_radius=300.0), (1500.0, 11500.0), objective,
                     max_iterations=3000, seed=2)  # fmt: skip
    rises, reparent = [], search._reparent

    def checked(j, new, motions, k, edge, sub, shift):
        before = search.node_cost[j]
        reparent(j, new, motions, k, edge, sub, shift)
        rises.append(search.node_cost[j] - before)

    search._reparent = checked
    search.run()
    assert len(rises) > 100 and max(rises) < 0.0
    nodes = np.arange(1, search.n)
    motions = search.motion.sampled(search._curves_into(nodes))
    expected = search.node_cost[search.parent[nodes]] + objective.motion_costs(motions)
    np.testing.assert_allclose(search.node_cost[nodes], expected, rtol=1e-9, atol=1e-6)


def test_an_area_made_for_a_shallower_draught_is_refused(area):
    import dataclasses

    shallow = dataclasses.replace(area, draught_m=6.0)  # the own ship draws 9 m
    result = plan(problem(shallow, own_ship(), (1000.0, 11500.0)), params(iterations=200))
    assert result.status == Status.NO_CHART and "6 m" in result.message and not result.waypoints


def test_the_tree_path_itself_is_a_track_the_ship_can_sail():
    """ReWire gives nodes new motions; the tree path itself (no shortcuts to hide it) must still be a
    track of the ship's turning radius in safe water, by the independent verifier."""
    import dataclasses

    wide = channel_area(width=3000.0, island=False)
    prob = problem(wide, own_ship(east=1500.0, turning_radius=500.0), (1500.0, 11500.0),
                   [target(1500.0, 8000.0, 180.0, 10.0, length=200.0)], plan_without_risk=False)  # fmt: skip
    for seed in range(1, 7):
        result = plan(prob, dataclasses.replace(params(iterations=3000, seed=seed), shortcut=False))
        assert result.status == Status.SUCCESS, result.message
        assert_verified(prob, result)


def test_a_caller_deadline_ends_the_search_before_its_own_budget(area):
    import time

    search = _search(area, own_ship(), (1000.0, 11500.0), time_budget_s=30.0, max_iterations=None)
    called = time.perf_counter()
    result = search.run(deadline=called + 0.2)
    ended = time.perf_counter()
    # the search's clock starts within the call; it ends at the deadline, far from the 30 s budget
    assert 0.2 <= ended - called and result.planning_time_s < 1.0


def test_a_new_node_within_three_steps_of_the_goal_takes_a_direct_leg_to_it():
    import shapely
    from planner_fixtures import FRAME

    from garrt_enc.area.navigable_area import NavigableArea

    water = NavigableArea.from_geometry(shapely.box(-2000, -2000, 2000, 3000), FRAME, draught_m=9.0)
    search = _search(water, own_ship(east=0.0, north=0.0, course_deg=0.0), (0.0, 800.0), step_m=300.0)
    new = search._extend(np.array([0.0, 300.0]), 0)
    assert new > 0 and search.goal_index > new  # 500 m from the goal: joined to it at once
    assert search.parent[search.goal_index] == new


def _shallow_by_rule(charted: NavigableArea) -> NavigableArea:
    """The channel as a stricter rule has it (a survey term, squat): its southern 2 km too shallow."""
    strict = charted.geometry.difference(shapely.box(0.0, 0.0, 2000.0, 2000.0))
    return NavigableArea.from_geometry(strict, FRAME, draught_m=9.0, clearance_m=0.5, source="stricter rule")


def test_an_own_ship_in_water_the_rule_calls_too_shallow_is_planned_out_of_it_by_the_charted_depths():
    charted = channel_area(island=False)
    strict, goal = _shallow_by_rule(charted), (1000.0, 8000.0)
    prob = problem(strict, own_ship(1000.0, 300.0), goal)
    refused = plan(prob, params(iterations=800))
    assert refused.status == Status.START_NOT_NAVIGABLE and not refused.waypoints

    result = plan(dataclasses.replace(prob, charted_area=charted), params(iterations=800))
    assert result.waypoints and result.charted_depths_only, result.message
    assert result.message.startswith(CHARTED_DEPTHS_ONLY) and "outside the navigable area" in result.message
    # the independent verifier: the hull in the charted water, from the own ship to the goal in the rule's
    assert_verified(dataclasses.replace(prob, area=charted), result)
    assert strict.contains(*goal)


def test_without_wider_charted_water_the_refusal_stands():
    charted = channel_area(island=False)
    strict = _shallow_by_rule(charted)
    prob = problem(strict, own_ship(1000.0, 300.0), (1000.0, 8000.0), charted_area=strict)
    result = plan(prob, params(iterations=800))
    assert result.status == Status.START_NOT_NAVIGABLE and not result.charted_depths_only
    assert "charted" not in result.message


@pytest.mark.parametrize(
    ("east", "north", "course_deg", "goal"),
    [
        (1000.0, 2100.0, 180.0, (1000.0, 8000.0)),  # in the rule's water, only heading for the shallows
        (1000.0, 300.0, 0.0, (1000.0, 1000.0)),  # in the shallows, and the goal too
    ],
)
def test_the_fallback_is_only_a_way_out_to_the_rules_water(east, north, course_deg, goal):
    charted = channel_area(island=False)
    prob = problem(_shallow_by_rule(charted), own_ship(east, north, course_deg), goal, charted_area=charted)
    result = plan(prob, params(iterations=400))
    assert result.status in (Status.START_NOT_NAVIGABLE, Status.GOAL_NOT_NAVIGABLE), result.message
    assert not result.charted_depths_only and not result.waypoints


def test_fallback_water_made_for_another_clearance_is_not_planned_in():
    charted = channel_area(island=False)
    other = NavigableArea.from_geometry(charted.geometry, FRAME, draught_m=9.0, clearance_m=0.0)
    prob = problem(_shallow_by_rule(charted), own_ship(1000.0, 300.0), (1000.0, 8000.0), charted_area=other)
    result = plan(prob, params(iterations=400))
    assert result.status == Status.START_NOT_NAVIGABLE and not result.charted_depths_only
