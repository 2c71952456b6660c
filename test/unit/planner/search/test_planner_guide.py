"""Guide paths and density samples: the search sails the navigation mesh's guide into the tree as
motions the ship can sail, the cheapest guide follows a density lane at an independently integrated
cost, the density sampler draws in proportion to F, and the planner keeps its caches per input."""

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
from scipy.stats import chisquare

from garrt_enc.area.navigable_area import NavigableArea
from garrt_planner.density.grid import DensityGrid
from garrt_planner.planning.planner import plan
from garrt_planner.planning.problem import PlannerParameters, Status
from garrt_planner.search import samplers
from garrt_planner.search.cache import IdentityCache
from garrt_planner.search.guide import MESH_EDGE_M, cheapest_guide, shortest_guide
from garrt_planner.search.motion_validator import MotionValidator
from garrt_planner.search.objective import grounding_aware_objective
from garrt_planner.search.samplers import DensitySampler, InformedSampler

KNOT = 1852.0 / 3600.0


def zigzag_area(width: float = 400.0, arm: float = 3000.0, bends: int = 4) -> NavigableArea:
    """A channel `width` wide, north, then east or west in turn, `bends` times."""
    legs, x = [shapely.box(0, 0, width, arm)], 0.0
    for k in range(bends):
        y = (k + 1) * (arm - width)
        west = x - arm + width if k % 2 else x
        legs.append(shapely.box(west, y, west + arm, y + width))
        x = west + arm - width if k % 2 == 0 else west
        legs.append(shapely.box(x, y, x + width, y + arm))
    return NavigableArea.from_geometry(shapely.union_all(legs), FRAME, draught_m=9.0)


def _ship(east, north, course_deg, radius=200.0, length=100.0):
    return dataclasses.replace(own_ship(east, north, course_deg, 10.0, radius), length=length)


def test_a_guide_sailed_into_the_tree_is_a_track_the_ship_can_sail_in_a_winding_channel():
    """With the guide the first iteration already holds a path, and the independent verifier finds
    its swept track in the water at the turning radius; sampling alone finds none in as many."""
    area = zigzag_area()
    prob = problem(area, _ship(200.0, 150.0, 0.0), (200.0, 4 * 2600.0 + 2800.0))
    guided = plan(prob, params(iterations=1, w1=0.0))
    assert guided.status == Status.NO_RISK and guided.first_solution_s is not None, guided.message
    assert_verified(prob, guided)
    unguided = plan(prob, dataclasses.replace(params(iterations=1, w1=0.0), guide=False))
    assert unguided.status == Status.NO_PATH


def test_water_that_winds_out_of_the_guide_window_is_found_in_the_whole_area():
    """Two channels 3 km apart, joined only 19 km north: the window around start and goal (3 km
    around them) holds no water between them, so only the whole area's mesh gives the guide. With one
    iteration only a guide can give a path, and the verifier finds its swept track in the water."""
    channels = [
        shapely.box(0, 0, 400, 20000),
        shapely.box(3000, 0, 3400, 20000),
        shapely.box(0, 19600, 3400, 20000),
    ]
    area = NavigableArea.from_geometry(shapely.union_all(channels), FRAME, draught_m=9.0)
    prob = problem(area, _ship(200.0, 1000.0, 0.0), (3200.0, 1000.0))
    result = plan(prob, params(iterations=1, w1=0.0))
    assert result.status == Status.NO_RISK and result.length_m > 2 * 18000.0, result.message
    assert_verified(prob, result)


def test_the_whole_area_mesh_is_made_only_when_it_fits_the_deadline():
    """The channels above beside a sea 40 km square: the whole area's mesh takes seconds to make. A
    plan with a 0.3 s budget does not wait for it (the search samples on); once the mesh is kept, a
    plan with that budget takes its guide."""
    channels = [shapely.box(0, 0, 400, 20000), shapely.box(3000, 0, 3400, 20000), shapely.box(0, 19600, 3400, 20000),
                shapely.box(60000, 0, 100000, 40000)]  # fmt: skip
    area = NavigableArea.from_geometry(shapely.union_all(channels), FRAME, draught_m=9.0)
    prob = problem(area, _ship(200.0, 1000.0, 0.0), (3200.0, 1000.0))
    live = params(iterations=10**6, w1=0.0)
    live = dataclasses.replace(live, search=dataclasses.replace(live.search, time_budget_s=0.3))
    hurried = plan(prob, live)
    assert hurried.planning_time_s < 0.3 * 1.1, hurried.message
    assert (
        plan(prob, params(iterations=1, w1=0.0)).status == Status.NO_RISK
    )  # no deadline: the whole mesh made
    kept = plan(prob, live)
    assert kept.status == Status.NO_RISK and kept.length_m > 2 * 18000.0, kept.message


def test_every_motion_of_an_adopted_guide_is_valid_and_its_costs_are_the_objective_s():
    from garrt_planner.search.rrt_star import RRTStar
    from garrt_planner.search.search_types import SearchParameters

    area = zigzag_area()
    own = _ship(200.0, 150.0, 0.0)
    validator = MotionValidator(area, own)
    objective = grounding_aware_objective(1.0, 1.0, lane_density(area, 200.0, sigma=100.0))
    mesh = area.navigation_mesh(validator.water_margin_m, MESH_EDGE_M)
    goal = (200.0, 4 * 2600.0 + 2800.0)
    guide = cheapest_guide(mesh, own.position, np.array(goal), objective)
    search = RRTStar(validator, objective, InformedSampler(area.triangulation_sampler(), area), goal,
                     SearchParameters(time_budget_s=None, max_iterations=1))  # fmt: skip
    assert search.adopt_guide(guide.points) > 5 and search.goal_index > 0
    nodes = np.arange(1, search.n)
    motions = search.motion.sampled(search._curves_into(nodes))
    assert validator.valid(motions, search.length[search.parent[nodes]] / validator.speed).all()
    np.testing.assert_allclose(search.node_cost[nodes],
                               search.node_cost[search.parent[nodes]] + objective.motion_costs(motions), rtol=1e-9)  # fmt: skip
    # the first motion leaves the root on the root's course (no turn on the spot)
    first = search._curves_into(np.array([nodes[search.parent[nodes] == 0][0]]))
    assert first.course[0] == own.course


def test_a_guide_the_ship_cannot_sail_to_the_goal_leaves_the_tree_as_it_was():
    """Head-on on one line: the straight guide runs through the target's comfort zone (the ships meet
    about 3.4 km north, on the line), so no motion along it reaches the goal and the nodes it added
    are taken out again, of the tree, its children lists and its nearest-node grid."""
    from garrt_planner.search.rrt_star import RRTStar
    from garrt_planner.search.search_types import SearchParameters

    area = channel_area(island=False)
    own, goal = own_ship(1000.0, 300.0, 0.0, 12.0), (1000.0, 11900.0)
    validator = MotionValidator(area, own, targets=[target(1000.0, 6000.0, 180.0, 10.0)])
    search = RRTStar(validator, grounding_aware_objective(0.0, 1.0, None),
                     InformedSampler(area.triangulation_sampler(), area), goal,
                     SearchParameters(time_budget_s=None, max_iterations=300, seed=5))  # fmt: skip
    assert search.adopt_guide(np.array([own.position, goal])) == 0
    assert search.n == 1 and search.goal_index < 0 and search.children == [[]]
    assert [i for cell in search.neighbours.grid.cells.values() for i in cell] == [0]
    result = search.run()  # the search goes on from the root alone
    assert result.path is not None and validator.track_valid(result.path.curves)


def test_a_bend_too_tight_beside_the_goal_is_cut_by_a_motion_straight_to_the_goal():
    """Open water with an island east of the guide, which runs 3,500 m north, then 150 m east to the
    goal. With a turning radius of 500 m the goal lies inside the turning circle of every point near
    the corner, so following the guide to its end costs a loop; the island blocks the motion from
    the root straight to the goal, so a node along the guide, past the island, must turn for the
    goal. The adopted path costs at most the guide's length (3,650 m) plus the guide's slack."""
    from garrt_planner.search.guide_sailing import GUIDE_COST_SLACK
    from garrt_planner.search.rrt_star import RRTStar
    from garrt_planner.search.search_types import SearchParameters

    water = shapely.box(0.0, 0.0, 6000.0, 6000.0).difference(shapely.box(940.0, 1500.0, 1300.0, 2500.0))
    area = NavigableArea.from_geometry(water, FRAME, draught_m=9.0)
    own = _ship(900.0, 500.0, 0.0, radius=500.0)
    guide = np.array([own.position, (900.0, 4000.0), (1050.0, 4000.0)])
    search = RRTStar(MotionValidator(area, own), grounding_aware_objective(0.0, 1.0, None),
                     InformedSampler(area.triangulation_sampler(), area), guide[-1],
                     SearchParameters(time_budget_s=None, max_iterations=1))  # fmt: skip
    assert search.adopt_guide(guide) > 0 and search.goal_index > 0
    assert search.parent[search.goal_index] != 0  # not from the root: the island is in the way
    assert search.node_cost[search.goal_index] <= 3650.0 * (1.0 + GUIDE_COST_SLACK)


def _integral(points: np.ndarray, density: DensityGrid, w1: float, w2: float, spacing: float = 2.0) -> float:
    """w1 integral of (1 - F) + w2 length along a polyline, by numpy on a fine spacing (the trapezoid rule)."""
    total = 0.0
    for a, b in zip(points[:-1], points[1:], strict=True):
        length = float(np.hypot(*(b - a)))
        t = np.linspace(0.0, 1.0, max(2, int(length / spacing) + 1))
        p = a + t[:, None] * (b - a)
        total += float(np.trapezoid(w1 * (1.0 - density.values_at(p[:, 0], p[:, 1])) + w2, t * length))
    return total


def test_the_cheapest_guide_follows_the_lane_at_its_integrated_cost():
    area = channel_area(width=3000.0, island=False)
    density = lane_density(area, lane_east=2400.0)
    objective = grounding_aware_objective(1.0, 0.2, density)
    mesh = area.navigation_mesh(50.0, MESH_EDGE_M)
    start, goal = np.array([1500.0, 300.0]), np.array([1500.0, 11500.0])
    guide = cheapest_guide(mesh, start, goal, objective)
    assert guide.cost == pytest.approx(_integral(guide.points, density, 1.0, 0.2), rel=2e-3)
    # no dearer than a hand-drawn path that joins the lane and leaves it late
    by_hand = np.array([start, [2400.0, 1500.0], [2400.0, 10300.0], goal])
    assert guide.cost <= _integral(by_hand, density, 1.0, 0.2)
    assert np.abs(guide.points[1:-1, 0] - 2400.0).min() < 100.0


def test_density_samples_are_drawn_in_proportion_to_f():
    res = 100.0
    east, north = np.arange(0.0, 2000.0, res), np.arange(0.0, 1000.0, res)
    values = np.exp(-0.5 * ((east[None, :] - 1200.0) / 300.0) ** 2) * (0.5 + north[:, None] / 2000.0)
    grid = DensityGrid(FRAME.origin_lat, FRAME.origin_lon, 0.0, 0.0, res, values, 300.0, 300.0, 9.0, 1)
    water = shapely.box(-50.0, -50.0, 1950.0, 950.0)  # the cells' squares exactly
    sampler = DensitySampler(grid, water)
    points = sampler.sample(200_000, np.random.default_rng(4))
    assert shapely.contains_xy(water, points[:, 0], points[:, 1]).all()
    rows, cols = np.round(points[:, 1] / res).astype(int), np.round(points[:, 0] / res).astype(int)
    counts = np.bincount(rows * len(east) + cols, minlength=values.size)
    expected = values.ravel() / values.sum() * len(points)
    assert chisquare(counts, expected).pvalue > 1e-3


def test_the_density_share_of_a_mixture_is_its_share_of_samples():
    area = channel_area(width=3000.0, island=False)
    density = lane_density(area, lane_east=2400.0, sigma=60.0)
    dense = DensitySampler(density, area.geometry)
    rng = np.random.default_rng(1)
    for share in (0.0, 0.3, 1.0):
        points = InformedSampler(area.triangulation_sampler(), area, dense, share).sample(20_000, rng)
        near_lane = (np.abs(points[:, 0] - 2400.0) < 300.0).mean()
        uniform_near = 600.0 / 3000.0  # the lane's band is a fifth of the channel
        assert near_lane == pytest.approx(share * 1.0 + (1.0 - share) * uniform_near, abs=0.02)
    with pytest.raises(ValueError, match="density_share"):
        PlannerParameters(density_share=1.5)


def test_a_density_without_any_f_in_the_water_leaves_the_search_uniform():
    area = channel_area(width=2000.0, island=False)
    empty = dataclasses.replace(lane_density(area, 1000.0), values=np.zeros((4, 4)))
    assert DensitySampler.over(empty, area.geometry) is None
    result = plan(problem(area, own_ship(), (1000.0, 11500.0), density=empty), params(iterations=300))
    assert result.status == Status.NO_RISK and result.waypoints


def test_a_sampler_registered_by_its_name_is_one_the_planner_takes(monkeypatch):
    """A new uniform sampler is one class under @uniform_sampler: the planner's parameters accept its
    name, the node parameter describes it and the search is set up with it."""
    monkeypatch.setitem(samplers.SAMPLERS, "wrapped", None)  # undone after the test
    monkeypatch.setitem(samplers._NOTES, "wrapped", "")

    @samplers.uniform_sampler("wrapped", "a test's")
    class WrappedSampler:
        made: list[WrappedSampler] = []

        def __init__(self, area: NavigableArea) -> None:
            self.base = area.triangulation_sampler()
            self.seconds_per_sample = self.base.seconds_per_sample
            self.made.append(self)

        def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
            return self.base.sample(n, rng)

    assert samplers.sampler_choices().endswith(", rejection (the baseline) or wrapped (a test's)")
    area = channel_area(width=2000.0, island=False)
    result = plan(problem(area, own_ship(), (1000.0, 11500.0)),
                  dataclasses.replace(params(iterations=300), sampler="wrapped"))  # fmt: skip
    assert result.status == Status.NO_RISK and WrappedSampler.made


def test_the_identity_cache_keeps_values_for_the_same_objects_only():
    cache, made = IdentityCache(), []

    class Grid:
        pass

    def make():
        made.append(1)
        return len(made)

    a, b = Grid(), Grid()
    assert cache.get((a,), 1.0, make) == 1 and cache.get((a,), 1.0, make) == 1
    assert cache.get((b,), 1.0, make) == 2  # another object, though equal in every field
    assert cache.get((a,), 2.0, make) == 3  # other parameters
    assert math.isclose(len(made), 3)


def test_the_identity_cache_is_shared_safely_by_threads():
    """The worker and what-if threads of the live node use one cache: many threads switching every
    microsecond, each keeping more inputs than the cache holds, never break it."""
    import sys
    import threading

    from garrt_planner.search.cache import ENTRIES

    cache, errors = IdentityCache(), []

    class Grid:
        pass

    def hammer():
        inputs = [Grid() for _ in range(4 * ENTRIES)]
        try:
            for i in range(5000):
                assert cache.get((inputs[i % len(inputs)],), i % 7, lambda i=i: i % 7) == i % 7
        except Exception as error:  # noqa: BLE001 - any error of a thread is the failure
            errors.append(repr(error))

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        threads = [threading.Thread(target=hammer) for _ in range(4)]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
    finally:
        sys.setswitchinterval(interval)
    assert errors == []


def test_no_guide_from_outside_the_mesh_and_the_mesh_keeps_to_its_window():
    area = channel_area(width=3000.0, island=False)
    objective = grounding_aware_objective(1.0, 1.0, lane_density(area, 1500.0))
    box = (0.0, 2000.0, 3000.0, 7000.0)
    mesh = area.navigation_mesh(50.0, MESH_EDGE_M, box)
    inside = shapely.intersection(area.eroded(50.0), shapely.box(*box)).buffer(1e-6)
    assert shapely.covers(inside, shapely.polygons(mesh.vertices[mesh.triangles])).all()
    start, outside = np.array([1500.0, 3000.0]), np.array([1500.0, 9000.0])  # beyond the window
    assert cheapest_guide(mesh, start, outside, objective) is None
    assert shortest_guide(mesh, start, np.array([20.0, 3000.0]), objective) is None  # inside the margin
    assert cheapest_guide(mesh, start, np.array([1500.0, 6500.0]), objective) is not None


@pytest.mark.parametrize(("w1", "w2"), [(1.0, 0.0), (1.0, 1.0), (0.0, 1.0)])
def test_a_curve_that_does_not_exist_is_bounded_infinitely_whatever_the_weights(w1, w2):
    """The informed pruning skips motions on their lower bound: a missing curve (an infinite
    straight, the point inside the turning circles) must never look cheap, with or without w2."""
    from garrt_planner.search.motion_validator import Motions
    from garrt_planner.search.steering import Curves

    area = channel_area(width=3000.0, island=False)
    rows = np.array([[1.0, 0.0, math.inf, 1.0, 0.0], [1.0, 0.5, 800.0, 1.0, 0.0]])
    curves = Curves(np.array([[1500.0, 3000.0]] * 2), np.zeros(2), rows, 500.0)
    low, high = grounding_aware_objective(w1, w2, lane_density(area, 1500.0)).motion_bounds(
        Motions(curves, 1.0)
    )
    assert low[0] == high[0] == math.inf
    straight_line_length = 0.5 * 500.0 + 800.0  # a 0.5 rad turn of radius 500 m, then 800 m
    assert 0.0 <= low[1] <= high[1] <= (w1 + w2) * straight_line_length + 1e-9
