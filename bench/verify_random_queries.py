"""Random planning queries on the real Chesapeake chart, each plan checked by the independent verifier.

Each query: a draught class, a start and a goal drawn uniformly in the water navigable for it
(3-12 km apart), a random own course up to 60 degrees off the goal, a ship of 50-300 m turning at
100-800 m, and 0-3 targets (some placed on the straight line ahead and coming the other way or
crossing, so that they are at risk). The plan is made on the SIMPLIFIED area and verified against the
UNSIMPLIFIED area of the same chart (garrt_planner.verification.check.verify_waypoints: the swept track
rebuilt from the waypoints, the hull at half the beam in water at least draught + clearance deep,
turns no tighter than the turning radius, never in a target's domain, COLREGs sides), and then sailed
by the simulated own ship (its hull in the water, its track within the plan's cross-track allowance).
Writes bench/results/verify.json (counts by status, violations, simulated groundings and strays,
planning-time percentiles, time).

With `--baseline REV` the same queries are also planned by the planner of an earlier commit (its
src/ unpacked by `git archive` and run in a subprocess), and each of its plans is judged as the ship
would sail it: from its position and course, turning at its turning radius towards the first waypoint
and through each later one by the fillet of the corner, hull at half the beam (planning/track.py's
fillet_track, then the same verifier and simulation): the NO_PATH rate and the violations before and
after, side by side.

    python bench/verify_random_queries.py [--queries 1000] [--seed 1] [--baseline 1cced7b]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np
import shapely

REPO = Path(__file__).resolve().parents[1]
for _package in ("garrt_enc", "garrt_ais_sim", "garrt_planner"):
    sys.path.insert(0, str(REPO / "src" / _package))

from garrt_planner.encounter.kinematics import OwnShip, Vessel  # noqa: E402
from garrt_planner.planning.planner import plan  # noqa: E402
from garrt_planner.planning.problem import PlannerParameters, PlanningProblem, Status  # noqa: E402
from garrt_planner.planning.track import fillet_track, track_corners  # noqa: E402
from garrt_planner.search.search_types import SearchParameters  # noqa: E402
from garrt_planner.verification.check import check_simulated, verify_waypoints  # noqa: E402
from garrt_planner.verification.ship import ship_from_record, target_from_record  # noqa: E402

CELL = (
    Path(os.environ.get("GARRT_SHARED_DATA", REPO.parent / "shared" / "data")) / "enc/US4MD81M/US4MD81M.000"
)
GEOFILTER = (
    -76.52,
    38.55,
    -76.36,
    38.85,
)  # the bay around its deep channel, Cove Point to Annapolis approaches
DRAUGHTS_M = (5.0, 7.0, 9.5)
CLEARANCE_M = 0.5
SIMPLIFY_M = 10.0
DISTANCE_M = (3000.0, 12000.0)  # start-goal distance range
KNOT = 1852.0 / 3600.0
FOLLOWABLE = (Status.SUCCESS, Status.NO_RISK, Status.STAND_ON)
_DEFAULTS = SearchParameters()
SEARCH = {  # what the planner node and `garrt plan` use unless told otherwise
    "time_budget_s": _DEFAULTS.time_budget_s,
    "max_iterations": _DEFAULTS.max_iterations,
    "step_m": _DEFAULTS.step_m,
}
RESULT = REPO / "bench" / "results" / "verify.json"


def build_areas(draughts=DRAUGHTS_M, geofilter=GEOFILTER) -> dict[float, tuple]:
    """(simplified, raw) navigable areas per draught, in one frame."""
    from garrt_enc.area.builder import build_navigable_area
    from garrt_enc.chart.reader import read_charts
    from garrt_enc.chart.under_keel import UnderKeelClearance

    chart = read_charts([CELL])
    areas = {}
    for draught in draughts:
        terms = UnderKeelClearance.charted_only(draught, CLEARANCE_M)  # the paper's rule
        simplified, _ = build_navigable_area(chart, terms, geofilter, simplify_m=SIMPLIFY_M)
        raw, _ = build_navigable_area(chart, terms, geofilter, simplify_m=0.0, origin=simplified.frame)
        areas[draught] = (simplified, raw)
    return areas


def _pair(area, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A start and a goal in the same connected water, DISTANCE_M apart."""
    sampler, parts = area.triangulation_sampler(), shapely.get_parts(area.geometry)
    while True:
        points = sampler.sample(64, rng)
        gaps = np.linalg.norm(points[1:] - points[0], axis=1)
        part = parts[shapely.contains_xy(parts, *points[0])]
        same = shapely.contains_xy(part[0], points[1:, 0], points[1:, 1]) if len(part) else False
        ok = np.flatnonzero((gaps >= DISTANCE_M[0]) & (gaps <= DISTANCE_M[1]) & same)
        if len(ok):
            return points[0], points[1 + ok[0]]


def random_query(areas: dict, rng: np.random.Generator, index: int):
    """(simplified area, raw area, own ship, goal, targets) of one query."""
    draught = float(rng.choice(list(areas)))
    simplified, raw = areas[draught]
    start, goal = _pair(simplified, rng)
    heading = math.atan2(*(goal - start))  # east, north -> course from north
    course = (heading + math.radians(rng.uniform(-60.0, 60.0))) % (2 * math.pi)
    speed = rng.uniform(6.0, 14.0) * KNOT
    length = float(rng.uniform(50.0, 300.0))
    turning_radius = float(rng.uniform(100.0, 800.0))
    own = OwnShip(float(start[0]), float(start[1]), course, speed, length, 0, draught, turning_radius)
    targets = []
    for k in range(int(rng.integers(0, 4))):
        t_length = float(rng.uniform(50.0, 250.0))
        t_speed = float(rng.uniform(2.0, 14.0) * KNOT)
        if rng.random() < 0.6:  # on the line ahead: coming the other way, or crossing
            at = start + rng.uniform(0.3, 0.8) * (goal - start)
            t_course = (
                heading + math.pi + rng.normal(0.0, 0.1) if rng.random() < 0.5 else heading - math.pi / 2
            )
            at = at - 200.0 * k * np.array([math.sin(t_course), math.cos(t_course)])
        else:  # anywhere in the water, any course
            at = simplified.triangulation_sampler().sample(1, rng)[0]
            t_course = rng.uniform(0.0, 2 * math.pi)
        targets.append(
            Vessel(float(at[0]), float(at[1]), t_course % (2 * math.pi), t_speed, t_length, 1000 + k)
        )
    return simplified, raw, own, (float(goal[0]), float(goal[1])), targets


# Run by the earlier commit's Python: its planner on the queries, in its own process.
BASELINE_RUNNER = """
import json, sys
for package in ("garrt_enc", "garrt_ais_sim", "garrt_planner"):
    sys.path.insert(0, f"{sys.argv[1]}/src/{package}")
from garrt_enc.area_builder import build_navigable_area
from garrt_enc.chart_reader import read_charts
from garrt_planner.kinematics import OwnShip, Vessel
from garrt_planner.planner import PlannerParameters, PlanningProblem, plan
from garrt_planner.rrt_star import SearchParameters
spec = json.load(open(sys.argv[2]))
chart = read_charts([spec["cell"]])
areas = {d: build_navigable_area(chart, d, spec["clearance_m"], spec["geofilter"], simplify_m=spec["simplify_m"])[0]
         for d in spec["draughts_m"]}
out = []
for q in spec["queries"]:
    problem = PlanningProblem(areas[q["draught_m"]], OwnShip(*q["own"]), tuple(q["goal"]),
                              [Vessel(*t) for t in q["targets"]], plan_without_risk=True)
    result = plan(problem, PlannerParameters(w1=0.0, w2=1.0, search=SearchParameters(seed=q["seed"], **spec["search"])))
    points = None if result.points is None else result.points.tolist()
    out.append({"status": result.status.name, "points": points})
json.dump(out, open(sys.argv[3], "w"))
"""


def _query_record(own: OwnShip, goal: tuple, targets: list, seed: int) -> dict:
    return {"draught_m": own.draught, "seed": seed, "goal": list(goal),
            "own": [own.east, own.north, own.course, own.speed, own.length, 0, own.draught, own.turning_radius],
            "targets": [[t.east, t.north, t.course, t.speed, t.length, t.mmsi] for t in targets]}  # fmt: skip


def baseline_plans(revision: str, queries: list[dict], search: dict) -> list[dict]:
    """The earlier commit's planner on the queries: [{status, points}] in order."""
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(
            ["git", "-C", str(REPO), "archive", revision, "src"], capture_output=True, check=True
        )
        subprocess.run(["tar", "-x", "-C", tmp], input=archive.stdout, check=True)
        spec = {"cell": str(CELL), "clearance_m": CLEARANCE_M, "geofilter": list(GEOFILTER), "simplify_m": SIMPLIFY_M,
                "draughts_m": list(DRAUGHTS_M), "search": search, "queries": queries}  # fmt: skip
        (Path(tmp) / "queries.json").write_text(json.dumps(spec))
        subprocess.run([sys.executable, "-c", BASELINE_RUNNER, tmp, f"{tmp}/queries.json", f"{tmp}/plans.json"],
                       check=True)  # fmt: skip
        return json.loads((Path(tmp) / "plans.json").read_text())


def judge_baseline(plans: list[dict], judged: list[tuple]) -> dict:
    """The earlier plans as the ship sails them (see the module docstring): counts of what they do."""
    statuses: Counter = Counter(p["status"] for p in plans)
    water, unsailable, groundings, examples = 0, 0, 0, []
    for i, (p, (raw, own, goal, targets)) in enumerate(zip(plans, judged, strict=True)):
        if p["status"] not in {s.name for s in FOLLOWABLE} or not p["points"]:
            continue
        points = np.array(p["points"], float)
        track = fillet_track(own.position, own.course, points[1:], own.turning_radius)
        if track is None:  # corners the ship cannot turn at its radius
            unsailable += 1
            continue
        corners, wheel_over = track_corners(track)
        rows = np.column_stack([corners[:, 1], corners[:, 0], wheel_over])
        ship, seen = ship_from_record(own), [target_from_record(t) for t in targets]
        check = verify_waypoints(rows, ship, goal, raw.geometry, seen, p["status"])
        found = [v for v in check.violations if v.kind == "water"]
        water += bool(found)
        sailed = check_simulated(rows, ship_from_record(own, math.inf), raw.geometry)
        groundings += any(v.kind == "water" for v in sailed.violations)
        if found and len(examples) < 20:
            examples.append(
                {"query": i, "worst_excursion_m": check.worst_excursion_m, "violation": str(found[0])}
            )
    return {"statuses": dict(sorted(statuses.items())), "plans_leaving_safe_water": water,
            "plans_with_corners_too_tight_to_sail": unsailable, "simulated_groundings": groundings,
            "examples": examples}  # fmt: skip


def run_queries(
    areas: dict,
    count: int,
    seed: int = 1,
    progress: bool = True,
    search: dict = SEARCH,
    baseline: str | None = None,
) -> dict:
    """Plan and verify `count` random queries; the summary that verify.json holds."""
    rng = np.random.default_rng(seed)
    records, judged = [], []
    statuses: Counter = Counter()
    violations: list[dict] = []
    simulated: list[dict] = []
    planning_times, at_risk_queries, clearances = [], 0, []
    start = time.perf_counter()
    for i in range(count):
        simplified, raw, own, goal, targets = random_query(areas, rng, i)
        records.append(_query_record(own, goal, targets, seed * 100003 + i))
        judged.append((raw, own, goal, targets))
        problem = PlanningProblem(simplified, own, goal, targets, plan_without_risk=True)
        params = PlannerParameters(w1=0.0, w2=1.0, search=SearchParameters(seed=seed * 100003 + i, **search))
        result = plan(problem, params)
        statuses[result.status.name] += 1
        planning_times.append(result.planning_time_s)
        at_risk_queries += any(a.at_risk for a in result.assessments)
        if result.status in FOLLOWABLE:
            rows, status = result.waypoint_rows, result.status.name
            ship, seen = ship_from_record(own), [target_from_record(t) for t in targets]
            check = verify_waypoints(rows, ship, goal, raw.geometry, seen, status)
            violations += [{"query": i, "status": status, "violation": str(v)} for v in check.violations]
            for v in check.violations if progress else ():  # as found: a long run shows them at once
                print(f"verify_random_queries: query {i} ({status}): {v}", file=sys.stderr, flush=True)
            allowance = ship.allowance_m
            sailed = check_simulated(rows, ship, raw.geometry)
            simulated += [{"query": i, "violation": str(v)} for v in sailed.violations]
            clearances.append(
                (check.min_clearance_m, sailed.min_clearance_m, sailed.max_deviation_m / allowance)
            )
        if progress and (i + 1) % 50 == 0:
            print(f"verify_random_queries: {i + 1}/{count}, {len(violations)} violation(s), "
                  f"{dict(statuses)}", file=sys.stderr, flush=True)  # fmt: skip
    times = np.array(planning_times)
    budget = search["time_budget_s"]
    before = None
    if baseline is not None:
        if progress:
            print(
                f"verify_random_queries: the planner of {baseline} on the same queries ...",
                file=sys.stderr,
                flush=True,
            )
        before = {"revision": baseline, **judge_baseline(baseline_plans(baseline, records, search), judged)}
    return {
        "baseline": before,
        "queries": count,
        "seed": seed,
        "chart": CELL.name,
        "geofilter": list(GEOFILTER),
        "draughts_m": list(areas),
        "search": search,
        "statuses": dict(sorted(statuses.items())),
        "queries_with_a_target_at_risk": at_risk_queries,
        "verified_plans": sum(statuses[s.name] for s in FOLLOWABLE),
        "violations": len(violations),
        "violation_examples": violations[:20],
        "simulated_groundings": sum("water" in v["violation"] for v in simulated),
        "simulated_strays_beyond_allowance": sum("strays" in v["violation"] for v in simulated),
        "simulated_examples": simulated[:20],
        "least_clearance_m": {"planned": _least(clearances, 0), "simulated": _least(clearances, 1)},
        "largest_deviation_over_allowance": max((c[2] for c in clearances), default=None),
        "planning_time_s": {
            "median": float(np.median(times)),
            "p99": float(np.percentile(times, 99)),
            "max": float(times.max()),
            "budget": budget,
            "p99_within_budget_plus_10_percent": bool(np.percentile(times, 99) <= 1.1 * budget),
        },
        "seconds": time.perf_counter() - start,
    }


def _least(rows: list[tuple], k: int) -> float | None:
    return min((r[k] for r in rows), default=None)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--queries", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, default=RESULT)
    parser.add_argument("--baseline", metavar="REV", help="also plan the queries with this commit's planner")
    args = parser.parse_args()
    print("verify_random_queries: building the navigable areas ...", file=sys.stderr, flush=True)
    areas = build_areas()
    summary = run_queries(areas, args.queries, args.seed, baseline=args.baseline)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(summary, indent=1) + "\n")
    keys = (
        "statuses",
        "violations",
        "simulated_groundings",
        "simulated_strays_beyond_allowance",
        "planning_time_s",
        "seconds",
        "baseline",
    )
    print(json.dumps({k: summary[k] for k in keys}))
    return 1 if summary["violations"] or summary["simulated_groundings"] else 0


if __name__ == "__main__":
    sys.exit(main())
