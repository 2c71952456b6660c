"""Busy waters: how planning grows with the number of AIS targets in view, side by side in one run.

The problem: a head-on in open deep water (one 30 x 30 nmi depth area), the own ship at 12 kn with a
150 m hull and R 400 m, the target 3 nmi ahead on the reciprocal course, the goal 10 nmi ahead. To
it are added N far-off targets, none at risk: 8-14 nmi away, heading away from the own ship within
30 deg, at 8-14 kn: what traffic not at risk costs (a harbour approach has dozens in view; targets at
risk cost their full check in any case). Each N is planned with the same seeds and a 1 s budget; within
each seed the counts run in a shuffled order, so that load on the machine falls on all alike.
Reported per N: the median iterations in the budget and their ratio to N = 0, the first solution's
time and the planning time (median and worst), the statuses.

    python bench/bench_busy_waters.py [--seeds 3] [--quick]
Writes bench/results/busy_waters.json.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
for _package in ("garrt_enc", "garrt_ais_sim", "garrt_planner"):
    sys.path.insert(0, str(REPO / "src" / _package))

import shapely  # noqa: E402

from garrt_enc.area.navigable_area import NavigableArea  # noqa: E402
from garrt_enc.local_frame import LocalFrame  # noqa: E402
from garrt_enc.units import KNOT_M_S, NAUTICAL_MILE_M  # noqa: E402
from garrt_planner.encounter.kinematics import OwnShip, Vessel  # noqa: E402
from garrt_planner.planning.planner import plan  # noqa: E402
from garrt_planner.planning.problem import PlannerParameters, PlanningProblem  # noqa: E402
from garrt_planner.search.rrt_star import SearchParameters  # noqa: E402

HALF_SIDE_M = 15.0 * NAUTICAL_MILE_M
OPEN_WATER = NavigableArea.from_geometry(
    shapely.box(-HALF_SIDE_M, -HALF_SIDE_M, HALF_SIDE_M, HALF_SIDE_M), LocalFrame(55.5, 10.5), draught_m=9.0
)
OWN = OwnShip(0.0, 0.0, 0.0, 12.0 * KNOT_M_S, 150.0, 0, 9.0, 400.0)
HEAD_ON = Vessel(0.0, 3.0 * NAUTICAL_MILE_M, math.pi, 12.0 * KNOT_M_S, 150.0, 1)
GOAL = (0.0, 10.0 * NAUTICAL_MILE_M)
COUNTS = (0, 10, 30, 100)
BUDGET_S = 1.0
RESULT = REPO / "bench" / "results" / "busy_waters.json"


def far_targets(count: int, rng: np.random.Generator) -> list[Vessel]:
    """`count` targets 8-14 nmi from the own ship, heading away from it within 30 deg, 8-14 kn."""
    bearing = rng.uniform(0.0, 2.0 * math.pi, count)
    distance = rng.uniform(8.0, 14.0, count) * NAUTICAL_MILE_M
    course = (bearing + np.radians(rng.uniform(-30.0, 30.0, count))) % (2.0 * math.pi)
    speed = rng.uniform(8.0, 14.0, count) * KNOT_M_S
    east, north = distance * np.sin(bearing), distance * np.cos(bearing)
    return [Vessel(float(e), float(n), float(c), float(u), 150.0, 100 + i)
            for i, (e, n, c, u) in enumerate(zip(east, north, course, speed, strict=True))]  # fmt: skip


def one_plan(count: int, seed: int) -> dict:
    targets = [HEAD_ON, *far_targets(count, np.random.default_rng(seed))]
    problem = PlanningProblem(OPEN_WATER, OWN, GOAL, targets)
    params = PlannerParameters(w1=0.0, w2=1.0, search=SearchParameters(time_budget_s=BUDGET_S, seed=seed))
    result = plan(problem, params)
    at_risk = sum(a.at_risk for a in result.assessments)
    return {"status": result.status.name, "iterations": result.iterations, "at_risk": at_risk,
            "first_solution_s": result.first_solution_s, "planning_time_s": result.planning_time_s}  # fmt: skip


def summary(runs: list[dict], none: list[dict]) -> dict:
    iterations = statistics.median(r["iterations"] for r in runs)
    first = [r["first_solution_s"] for r in runs if r["first_solution_s"] is not None]
    times = [r["planning_time_s"] for r in runs]
    return {
        "median_iterations": iterations,
        "iterations_ratio_to_none": iterations / max(1.0, statistics.median(r["iterations"] for r in none)),
        "first_solution_s": {"median": statistics.median(first), "worst": max(first)} if first else None,
        "planning_time_s": {"median": statistics.median(times), "worst": max(times)},
        "statuses": sorted({r["status"] for r in runs}),
        "targets_at_risk": sorted({r["at_risk"] for r in runs}),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="one seed, not recorded")
    args = parser.parse_args()
    started = time.perf_counter()
    seeds = (1,) if args.quick else tuple(range(1, args.seeds + 1))
    one_plan(0, 0)  # compile and warm the caches outside the measurement
    runs: dict[int, list[dict]] = {n: [] for n in COUNTS}
    for seed in seeds:
        for n in np.random.default_rng(seed).permutation(COUNTS).tolist():
            runs[n].append(one_plan(n, seed))
            r = runs[n][-1]
            print(f"bench_busy_waters: seed {seed}, {n} far targets: {r['iterations']} iterations, first "
                  f"solution {r['first_solution_s']}, {r['status']}", file=sys.stderr, flush=True)  # fmt: skip
    report = {
        "budget_s": BUDGET_S, "seeds": list(seeds), "load_average_at_start": os.getloadavg()[0],
        "per_count": {str(n): summary(runs[n], runs[0]) for n in COUNTS},
        "runs": {str(n): runs[n] for n in COUNTS}, "wall_time_s": time.perf_counter() - started,
    }  # fmt: skip
    print(json.dumps(report["per_count"], indent=1))
    if not args.quick:
        RESULT.parent.mkdir(parents=True, exist_ok=True)
        RESULT.write_text(json.dumps(report, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
