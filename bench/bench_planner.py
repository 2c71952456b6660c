"""Planner benchmark on the NOAA cell US4MD81M (deep channel, draught 9.5 m + 0.5 m clearance).

Measured side by side in one run and written to bench/results/planner.json (plus planner.png):
1. convergence for w1 = 0 (no targets, no turning limit) against the exact optimum of a visibility
   graph of the water at the planner's margin (where its paths must stay; OMPL gets the same water):
   the best cost / optimum at 0.1, 0.25, 0.5, 1 and 2 s (median over seeds), and the time to the
   first solution;
2. OMPL 2.0.1 RRTstar and InformedRRTstar (PyPI wheel, when importable) on the same polygon with
   the same step, their path length / optimum at the same budgets and whether their path stays in
   the water (OMPL checks motions at discrete points);
3. iterations per second with w1 = 0, with w1 > 0 on a density grid, and with a head-on target;
4. the triangulation against the rejection sampler inside the planner (uninformed, so the samplers
   alone differ): the time to reach 1.05 x the optimum, with the rejection sampler's acceptance.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
for package in ("garrt_enc", "garrt_ais_sim", "garrt_planner"):
    sys.path.insert(0, str(REPO / "src" / package))

import shapely  # noqa: E402

from garrt_enc.area.builder import build_navigable_area  # noqa: E402
from garrt_enc.chart.reader import read_charts  # noqa: E402
from garrt_enc.chart.under_keel import UnderKeelClearance  # noqa: E402
from garrt_planner.density.grid import DensityGrid  # noqa: E402
from garrt_planner.encounter.kinematics import OwnShip, Vessel  # noqa: E402
from garrt_planner.planning.planner import plan  # noqa: E402
from garrt_planner.planning.problem import PlannerParameters, PlanningProblem  # noqa: E402
from garrt_planner.planning.setup import plan_validator  # noqa: E402
from garrt_planner.search.exact_shortest_path import shortest_path  # noqa: E402
from garrt_planner.search.search_types import SearchParameters  # noqa: E402

CELL = (
    Path(os.environ.get("GARRT_SHARED_DATA", REPO.parent / "shared" / "data")) / "enc/US4MD81M/US4MD81M.000"
)
GEOFILTER = (-76.50, 38.60, -76.30, 38.95)
START, GOAL = np.array([1015.0, 3571.0]), np.array([-3745.0, -7567.0])  # a bend: optimum 1.17 x straight line
BUDGETS_S = (0.1, 0.25, 0.5, 1.0, 2.0)
SEEDS = (1, 2, 3, 4, 5)
OMPL_SEEDS = (1, 2)
STEP_M = 300.0
RATE_ITERATIONS = 8000
SAMPLER_TARGET_RATIO = 1.05
SAMPLER_BUDGET_S = 4.0
RESULTS = REPO / "bench" / "results"


def finite_or_none(value):
    """JSON without Infinity/NaN: a budget without a solution is null."""
    if isinstance(value, dict):
        return {k: finite_or_none(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite_or_none(v) for v in value]
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def progress(text: str) -> None:
    print(f"bench_planner: {text}", file=sys.stderr, flush=True)


def best_at(trace: list[tuple[float, float]], t: float) -> float:
    costs = [c for s, c in trace if s <= t]
    return min(costs) if costs else float("inf")


def own_ship(course: float, turning_radius: float = 0.0) -> OwnShip:
    return OwnShip(START[0], START[1], course, 6.0, 180.0, 0, 9.5, turning_radius)


def lane_density(area, path: np.ndarray, sigma: float = 300.0, resolution: float = 50.0) -> DensityGrid:
    """A density F = exp(-d^2 / 2 sigma^2) of the distance d to a lane (the exact shortest path)."""
    x0, y0, x1, y1 = area.geometry.bounds
    east, north = np.arange(x0, x1, resolution), np.arange(y0, y1, resolution)
    ee, nn = np.meshgrid(east, north)
    d = shapely.distance(shapely.LineString(path), shapely.points(ee.ravel(), nn.ravel())).reshape(ee.shape)
    values = np.exp(-0.5 * (d / sigma) ** 2)
    frame = area.frame
    return DensityGrid(
        frame.origin_lat, frame.origin_lon, north[0], east[0], resolution, values, sigma, sigma, 9.5, 0
    )


def run_planner(area, seed, budget, iterations=None, sampler="triangulation", informed=True, w1=0.0,
                density=None, targets=(), turning_radius=0.0, course=None):  # fmt: skip
    """One plan from START to GOAL; the own ship heads for the goal unless a course is given."""
    course = float(np.arctan2(*(GOAL - START))) if course is None else course
    search = SearchParameters(
        step_m=STEP_M, time_budget_s=budget, max_iterations=iterations, seed=seed, informed=informed
    )
    problem = PlanningProblem(area, own_ship(course, turning_radius), tuple(GOAL), list(targets), density,
                              plan_without_risk=True)  # fmt: skip
    return plan(problem, PlannerParameters(w1=w1, w2=1.0, search=search, sampler=sampler, shortcut=False))


def margin_water(area):
    """The water run_planner's plans keep to: at the track's margin (half the beam, the cross-track
    allowance, the chord error) from unsafe water."""
    course = float(np.arctan2(*(GOAL - START)))
    problem = PlanningProblem(area, own_ship(course), tuple(GOAL), plan_without_risk=True)
    return plan_validator(problem, PlannerParameters(), [])[0].water


def convergence(area, optimum: float) -> dict:
    ratios = {b: [] for b in BUDGETS_S}
    first = []
    for seed in SEEDS:
        progress(f"convergence, seed {seed}")
        result = run_planner(area, seed, max(BUDGETS_S), iterations=10**7)
        for b in BUDGETS_S:
            ratios[b].append(best_at(result.trace, b) / optimum)
        first.append(result.first_solution_s)
    return {
        "cost_ratio_median": {str(b): statistics.median(r) for b, r in ratios.items()},
        "cost_ratio_max": {str(b): max(r) for b, r in ratios.items()},
        "first_solution_s": {"median": statistics.median(first), "max": max(first)},
    }


def ompl_runs(geometry, start: np.ndarray, goal: np.ndarray, optimum: float, budgets=BUDGETS_S,
              seeds=OMPL_SEEDS) -> dict:  # fmt: skip
    """OMPL's RRTstar and InformedRRTstar on a polygon from Python: path length / optimum per budget
    (median over seeds) and how many of their paths stay in the water."""
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError as error:
        return {"skipped": f"ompl not importable: {error}"}
    ou.setLogLevel(ou.LogLevel.LOG_NONE) if hasattr(ou, "setLogLevel") else None
    shapely.prepare(geometry)
    x0, y0, x1, y1 = geometry.bounds
    out = {}
    for name in ("RRTstar", "InformedRRTstar"):
        ratios, in_water = {b: [] for b in budgets}, []
        for seed in seeds:
            ou.RNG.setSeed(seed)
            for budget in budgets:
                progress(f"OMPL {name}, seed {seed}, {budget} s")
                space = ob.RealVectorStateSpace(2)
                bounds = ob.RealVectorBounds(2)
                bounds.setLow(0, x0), bounds.setHigh(0, x1), bounds.setLow(1, y0), bounds.setHigh(1, y1)
                space.setBounds(bounds)
                setup = og.SimpleSetup(space)
                setup.setStateValidityChecker(lambda s: bool(shapely.contains_xy(geometry, s[0], s[1])))
                start_state, goal_state = space.allocState(), space.allocState()
                start_state[0], start_state[1], goal_state[0], goal_state[1] = *start, *goal
                setup.setStartAndGoalStates(start_state, goal_state, 1.0)
                setup.setOptimizationObjective(
                    ob.PathLengthOptimizationObjective(setup.getSpaceInformation())
                )
                planner = getattr(og, name)(setup.getSpaceInformation())
                planner.setRange(STEP_M)
                setup.setPlanner(planner)
                solved = setup.solve(budget)
                if not setup.haveExactSolutionPath():
                    ratios[budget].append(float("inf"))
                    continue
                path = setup.getSolutionPath()
                pts = np.array(
                    [[path.getState(i)[0], path.getState(i)[1]] for i in range(path.getStateCount())]
                )
                ratios[budget].append(float(path.length()) / optimum)
                lines = shapely.linestrings(np.stack([pts[:-1], pts[1:]], axis=1))
                in_water.append(bool(shapely.covers(geometry, lines).all()))
                del solved
        out[name] = {
            "cost_ratio_median": {str(b): statistics.median(r) for b, r in ratios.items()},
            "paths_inside_water": f"{sum(in_water)}/{len(in_water)}",
        }
    return out


def rates(area, density) -> dict:
    """Iterations per second; with a turning limit the own ship heads north, along the channel (heading
    for the goal or along the optimum's first leg it faces a bank 174 m away that it cannot turn away
    from at R 500 m while keeping its 54 m margin)."""
    out = {}
    head_on = Vessel(
        *(0.5 * (START + GOAL) + [200.0, 0.0]), float(np.arctan2(*(START - GOAL))), 5.0, 150.0, 1
    )
    cases = {"w1=0": {}, "w1=1 density": {"w1": 1.0, "density": density},
             "w1=1 density + head-on target, R_min 500 m": {"w1": 1.0, "density": density, "targets": [head_on],
                                                              "turning_radius": 500.0, "course": 0.0}}  # fmt: skip
    for name, kw in cases.items():
        progress(f"iterations per second, {name}")
        cpu = time.process_time()
        result = run_planner(area, 1, None, iterations=RATE_ITERATIONS, **kw)
        cpu = time.process_time() - cpu
        out[name] = {"iterations_per_s": result.iterations / result.search.planning_time_s,
                     "iterations_per_cpu_s": result.iterations / cpu,
                     "first_solution_s": result.first_solution_s, "nodes": result.search.nodes}  # fmt: skip
    return out


def samplers(area, optimum: float) -> dict:
    out = {"acceptance_of_rejection": area.rejection_sampler().acceptance}
    for sampler in ("triangulation", "rejection"):
        times = []
        for seed in SEEDS:
            progress(f"sampler {sampler}, seed {seed}")
            result = run_planner(
                area, seed, SAMPLER_BUDGET_S, iterations=10**7, sampler=sampler, informed=False
            )
            hit = [t for t, c in result.trace if c <= SAMPLER_TARGET_RATIO * optimum]
            times.append(hit[0] if hit else float("inf"))
        out[sampler] = {"time_to_target_s_median": statistics.median(times), "times_s": times}
    out["note"] = "inside the planner a sample costs < 2 us either way against ~150 us per iteration"
    return out


def plot(area, exact_path, result, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import PathPatch

    from garrt_enc.area.plot import WATER_COLOUR, format_axes_km, polygon_path

    fig, (ax, conv) = plt.subplots(1, 2, figsize=(12, 7))
    ax.add_patch(PathPatch(polygon_path(area.geometry), facecolor=WATER_COLOUR, edgecolor="#2171b5", lw=0.4))
    ax.plot(exact_path[:, 0], exact_path[:, 1], "k--", label="exact optimum (visibility graph)")
    ax.plot(result.points[:, 0], result.points[:, 1], "C3", label="RRT*, 2 s")
    ax.set_xlim(-8000, 6000), ax.set_ylim(-10000, 6000)
    format_axes_km(ax)
    ax.legend(fontsize=8)
    t, c = zip(*result.trace, strict=True)
    conv.step(t, np.array(c) / float(np.linalg.norm(np.diff(exact_path, axis=0), axis=1).sum()), where="post")
    conv.set_xscale("log"), conv.set_xlabel("time [s]"), conv.set_ylabel("cost / optimum [-]")
    conv.set_title("w1 = 0 convergence (seed 1)")
    conv.grid(True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> int:
    start = time.perf_counter()
    chart = read_charts([CELL])
    area, _ = build_navigable_area(
        chart, UnderKeelClearance.charted_only(9.5, 0.5), GEOFILTER, simplify_m=10.0
    )
    water = margin_water(area)  # GARRT, OMPL and the optimum all in the water at the planner's margin
    optimum, _ = shortest_path(water, START, GOAL)
    _, exact_path = shortest_path(area.geometry, START, GOAL)  # the lane and the course of the rates
    progress(f"exact optimum {optimum:.1f} m (straight line {np.linalg.norm(GOAL - START):.1f} m)")
    results = {
        "machine": {
            "cpus": os.cpu_count(),
            "python": platform.python_version(),
            "load_average": os.getloadavg(),
        },
        "problem": {
            "cell": CELL.name,
            "geofilter": GEOFILTER,
            "area_km2": area.area_m2 / 1e6,
            "start": START.tolist(),
            "goal": GOAL.tolist(),
            "step_m": STEP_M,
            "optimum_m": optimum,
        },  # fmt: skip
        "convergence_w1_0": convergence(area, optimum),
        "ompl": ompl_runs(water, START, GOAL, optimum),
        "rates": rates(area, lane_density(area, exact_path)),
        "samplers_uninformed": samplers(area, optimum),
    }
    results["wall_time_s"] = time.perf_counter() - start
    results = finite_or_none(results)
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "planner.json").write_text(json.dumps(results, indent=1) + "\n")
    plot(area, exact_path, run_planner(area, 1, 2.0, iterations=10**7), RESULTS / "planner.png")
    print(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
