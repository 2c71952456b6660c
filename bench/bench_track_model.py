"""What the swept-track model costs the search: iterations per second on the Chesapeake head-on, side by side.

The scenario config/chesapeake_head_on.yaml (NOAA US4MD81M, the head-on target, R_min 500 m) with a
density lane (F = exp(-d^2 / 2 sigma^2) of the distance d to a line 300 m east of the route, so w1 > 0
has something to follow), planned by the same planner with
- the swept-track model: the ship's turns of 500 m, the hull and cross-track margin;
- the polyline-only model: the same search with a turning radius of 0 (straight legs, no arcs);
- the swept-track model with its compiled loops interpreted (NUMBA_DISABLE_JIT=1, in a subprocess):
  what numba earns.
Runs alternate between the models (REPEATS times each, iteration cap ITERATIONS, no time budget) so
that load on the machine falls on both alike; the median rate of each is recorded with its spread.
Writes bench/results/track_model.json.
"""

from __future__ import annotations

import dataclasses
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
for _package in ("garrt_enc", "garrt_ais_sim", "garrt_planner"):
    sys.path.insert(0, str(REPO / "src" / _package))

import shapely  # noqa: E402

from garrt_planner.density.grid import DensityGrid  # noqa: E402
from garrt_planner.planning.planner import plan  # noqa: E402
from garrt_planner.planning.scenario import build_problem, load_area, load_scenario, planner_parameters  # noqa: E402

SCENARIO = REPO / "config" / "chesapeake_head_on.yaml"
ITERATIONS = 4000
REPEATS = 5
LANE_OFFSET_M, LANE_SIGMA_M, RESOLUTION_M = 300.0, 200.0, 50.0
INTERPRETED_ITERATIONS = ITERATIONS  # the same tree sizes, for a fair rate
RESULT = REPO / "bench" / "results" / "track_model.json"


def progress(text: str) -> None:
    print(f"bench_track_model: {text}", file=sys.stderr, flush=True)


def problem_and_params(iterations: int):
    scenario = load_scenario(SCENARIO)
    area = load_area(scenario)
    problem = build_problem(scenario, area)
    x0, y0, x1, y1 = area.geometry.bounds
    east, north = np.arange(x0, x1, RESOLUTION_M), np.arange(y0, y1, RESOLUTION_M)
    ee, nn = np.meshgrid(east, north)
    lane = shapely.LineString([problem.own_ship.position, problem.goal]).offset_curve(LANE_OFFSET_M)
    d = shapely.distance(lane, shapely.points(ee.ravel(), nn.ravel())).reshape(ee.shape)
    frame = area.frame
    problem.density = DensityGrid(frame.origin_lat, frame.origin_lon, north[0], east[0], RESOLUTION_M,
                                  np.exp(-0.5 * (d / LANE_SIGMA_M) ** 2), LANE_SIGMA_M, LANE_SIGMA_M,
                                  problem.own_ship.draught, 0)  # fmt: skip
    params = planner_parameters(scenario)
    search = dataclasses.replace(params.search, time_budget_s=None, max_iterations=iterations)
    # The search's rate alone: a guide is made before the search but counted in its planning time
    # (bench_live_budget.py measures what the guides bring).
    return problem, dataclasses.replace(params, search=search, guide=False)


def one_run(problem, params, turning_radius: float) -> dict:
    own = dataclasses.replace(problem.own_ship, turning_radius=turning_radius)
    cpu, wall = time.process_time(), time.perf_counter()
    result = plan(dataclasses.replace(problem, own_ship=own), params)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    search_s = result.search.planning_time_s
    return {"status": result.status.name, "iterations": result.iterations, "nodes": result.search.nodes,
            "iterations_per_s": result.iterations / search_s, "iterations_per_cpu_s": result.iterations / cpu,
            "wall_s": wall, "cost": result.cost}  # fmt: skip


def interpreted() -> dict:
    """One run of the swept model with numba's loops interpreted, in a subprocess."""
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    code = (f"import sys; sys.path.insert(0, {str(REPO / 'bench')!r}); import bench_track_model as b, json; "
            f"p, q = b.problem_and_params({INTERPRETED_ITERATIONS}); "
            "print(json.dumps(b.one_run(p, q, p.own_ship.turning_radius)))")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _summary(runs: list[dict]) -> dict:
    rates = [r["iterations_per_s"] for r in runs]
    return {"iterations_per_s_median": statistics.median(rates), "iterations_per_s_min": min(rates),
            "iterations_per_s_max": max(rates),
            "iterations_per_cpu_s_median": statistics.median(r["iterations_per_cpu_s"] for r in runs),
            "statuses": sorted({r["status"] for r in runs}), "nodes_median": statistics.median(r["nodes"] for r in runs),
            "runs": runs}  # fmt: skip


def main() -> int:
    problem, params = problem_and_params(ITERATIONS)
    radius = problem.own_ship.turning_radius
    plan(problem, params)  # warm up: numba's cache, the eroded area
    runs: dict[str, list[dict]] = {"swept": [], "polyline": []}
    for k in range(REPEATS):
        for name, r in (("swept", radius), ("polyline", 0.0)):
            progress(f"{name}, run {k + 1}/{REPEATS}")
            runs[name].append(one_run(problem, params, r))
    progress("swept, loops interpreted")
    slow = interpreted()
    swept, polyline = _summary(runs["swept"]), _summary(runs["polyline"])
    results = {
        "scenario": SCENARIO.name, "turning_radius_m": radius, "w1": params.w1, "w2": params.w2,
        "density": f"lane {LANE_OFFSET_M:g} m east of the route, sigma {LANE_SIGMA_M:g} m",
        "iterations": ITERATIONS, "repeats": REPEATS, "load_average_before": os.getloadavg(),
        "swept": swept, "polyline": polyline,
        "swept_over_polyline": swept["iterations_per_s_median"] / polyline["iterations_per_s_median"],
        "interpreted": slow,
        "compiled_over_interpreted": swept["iterations_per_s_median"] / slow["iterations_per_s"],
        "target_iterations_per_s": 5000,
    }  # fmt: skip
    RESULT.parent.mkdir(parents=True, exist_ok=True)
    RESULT.write_text(json.dumps(results, indent=1) + "\n")
    print(json.dumps({k: v for k, v in results.items() if k not in ("swept", "polyline", "interpreted")}
                     | {"swept": swept["iterations_per_s_median"], "polyline": polyline["iterations_per_s_median"],
                        "interpreted": slow["iterations_per_s"]}, indent=1))  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
