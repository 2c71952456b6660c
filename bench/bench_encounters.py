"""Encounters in closed loop, scored by the COLREGs: every encounter type and sector limit, one to three
ships, targets that give way and that do not, stopped vessels, each AIS navigational status, open and
confined water.

Each case is sailed by `garrt_planner.planning.encounter_sim` (the supervisor and the planner deciding
each second, garrt_ais_sim's own ship sailing what they publish, targets on straight lines or giving
way by a starboard alteration) and scored per target in the manner of Woerner et al. (2019),
"Quantifying protocol evaluation for autonomous collision avoidance", Autonomous Robots 43: each rule
has an entry criterion (the encounter the case sets up, at risk by DCPA/TCPA) and an exit (the target
past its closest point), and within it the own ship's track is checked for what the rule asks:
the side it passes, the way and size of its first alteration (rule 8(b): readily apparent), the
closest approach against the comfort zone and a master's preferred passing distance, and, as the
stand-on vessel, keeping course and speed or an escalation by rule 17. docs/encounter-benchmark.md
gives every criterion. The expected obligation of each target is the case's design, never the
planner's classification.

    python bench/bench_encounters.py [--quick]

Writes bench/results/encounters.json; --quick runs a subset of six cases at a shorter budget and
writes out/encounters_quick.json.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
for _package in ("garrt_enc", "garrt_ais_sim", "garrt_planner"):
    sys.path.insert(0, str(REPO / "src" / _package))

import shapely  # noqa: E402

from garrt_enc.area.navigable_area import NavigableArea  # noqa: E402
from garrt_enc.local_frame import LocalFrame  # noqa: E402
from garrt_enc.units import KNOT_M_S  # noqa: E402
from garrt_planner.encounter.colregs import ESCALATED, ColregsParameters  # noqa: E402
from garrt_planner.encounter.kinematics import OwnShip, Vessel  # noqa: E402
from garrt_planner.planning.encounter_sim import (  # noqa: E402
    EncounterRun,
    EncounterSetup,
    GiveWay,
    SimTarget,
    TargetOutcome,
    at_bearing_on_collision_course,
    on_collision_course,
    simulate,
)
from garrt_planner.planning.problem import PlannerParameters  # noqa: E402

RESULT = REPO / "bench" / "results" / "encounters.json"
QUICK_RESULT = REPO / "out" / "encounters_quick.json"  # a try of the subset, not a recorded result
FRAME = LocalFrame(55.5, 10.5)
BUDGET_S, QUICK_BUDGET_S = 0.5, 0.25  # each plan's time budget (the node's default is 1 s)
DEFAULTS, COLREGS = PlannerParameters(), ColregsParameters()
# The passing distance a master wants in open water, and the alteration rule 8(b) calls readily apparent:
# the planner's own defaults, which the benchmark scores it against.
PREFERRED_CPA_M, READILY_APPARENT_DEG = DEFAULTS.preferred_cpa_m, DEFAULTS.min_alteration_deg
ESCALATION_NAMES = tuple(encounter.name for encounter in ESCALATED)  # rule 17(a)(ii) and 17(b)

OWN_SPEED = 12.0 * KNOT_M_S
OWN = OwnShip(0.0, 0.0, 0.0, OWN_SPEED, 150.0, 0, 8.0, 400.0)
TARGET_LENGTH_M = 100.0
MEET_S = 540.0  # on constant velocities the ships would meet this long after the start
AFTER_MEETING_S = 360.0  # sailed on past the meeting, for the passing and the return to the route
ROUTE_LENGTH_M = 30_000.0
OPEN_WATER = NavigableArea.from_geometry(
    shapely.box(-25_000, -25_000, 25_000, 35_000), FRAME, 9.0, 0.5, "open water"
)
CHANNEL_WIDTH_M, CHANNEL_ROUTE_EAST_M = 1800.0, 250.0  # the route 250 m east of the channel's centre line
CHANNEL = NavigableArea.from_geometry(shapely.box(-0.5 * CHANNEL_WIDTH_M - CHANNEL_ROUTE_EAST_M, -2000,
                                                  0.5 * CHANNEL_WIDTH_M - CHANNEL_ROUTE_EAST_M, 35_000),
                                      FRAME, 9.0, 0.5, "channel")  # fmt: skip
STOPPED_AHEAD_M = 3500.0  # a stopped vessel lies this far along the route
STATUS_NAMES = {0: "under way using engine", 1: "at anchor", 2: "not under command",
                3: "restricted manoeuvrability", 4: "constrained by her draught", 5: "moored", 6: "aground",
                7: "engaged in fishing", 8: "under way sailing", 15: "not defined"}  # fmt: skip
SEED = 22  # the stopped vessels' random courses


# ---- the cases -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Ship:
    """One target of a case and what the rules ask of the own ship towards it."""

    label: str
    vessel: Vessel
    expected: str  # "give_way", "stand_on" or "keep_clear"
    rule: str  # the rule that applies ("14", "15", "13", "17", "18", "not under way", "14(c)")
    gives_way_at_s: float | None = None  # the target alters 40 deg to starboard then (None: it keeps on)

    @property
    def speed_ratio(self) -> float:
        return self.vessel.speed / OWN_SPEED


@dataclass(frozen=True)
class Case:
    name: str
    water: str  # "open" or "confined"
    ships: tuple[Ship, ...]
    quick: bool = False  # in the --quick subset


def by_course(
    course_deg: float, ratio: float, mmsi: int, nav_status: int = 0, meet_s: float = MEET_S
) -> Vessel:
    """A target on `course_deg` (the own ship's course is 0) at `ratio` times its speed, on a collision course."""
    return on_collision_course(OWN, math.radians(course_deg), ratio * OWN_SPEED, meet_s, TARGET_LENGTH_M, mmsi,
                               nav_status)  # fmt: skip


def by_bearing(bearing_deg: float, ratio: float, mmsi: int, same_way: bool = False) -> Vessel:
    """A target the own ship sees at `bearing_deg` from its bow, on a collision course at `ratio` times its speed."""
    return at_bearing_on_collision_course(OWN, math.radians(bearing_deg), ratio * OWN_SPEED, MEET_S,
                                          TARGET_LENGTH_M, mmsi, same_way, nav_status=0)  # fmt: skip


def seen_from_target(bearing_deg: float, ratio: float, mmsi: int) -> Vessel:
    """A target on a collision course that sees the own ship at `bearing_deg` from its own bow: the
    course found on a 0.01 deg grid (relative position of the own ship: (v_target - v_own) T)."""
    courses = np.radians(np.arange(0.0, 360.0, 0.01))
    relative = ratio * np.column_stack([np.sin(courses), np.cos(courses)]) - [0.0, 1.0]
    seen = np.degrees(np.arctan2(relative[:, 0], relative[:, 1]) - courses)
    error = np.abs((seen - bearing_deg + 180.0) % 360.0 - 180.0)
    return by_course(math.degrees(courses[int(np.argmin(error))]), ratio, mmsi)


def stopped(side_m: float, mmsi: int, rng: np.random.Generator, nav_status: int = 0) -> Vessel:
    """A vessel lying stopped `side_m` off the route (> 0: to starboard), its COG random."""
    course = float(rng.uniform(0.0, 2 * math.pi))
    return Vessel(
        side_m, STOPPED_AHEAD_M, course, 0.0, TARGET_LENGTH_M, mmsi, heading=course, nav_status=nav_status
    )


def cases() -> list[Case]:
    rng = np.random.default_rng(SEED)
    give_way, stand_on, keep_clear = "give_way", "stand_on", "keep_clear"
    out = [
        Case("head-on", "open", (Ship("head-on", by_course(180, 1.0, 1), give_way, "14"),), quick=True),
        Case("head-on, 14 deg off reciprocal", "open", (Ship("head-on", by_course(166, 1.0, 1), give_way, "14"),)),
        Case("16 deg off reciprocal (doubt)", "open", (Ship("near head-on", by_course(164, 1.0, 1), give_way, "14(c)"),)),
        Case("crossing from starboard", "open", (Ship("crossing", by_course(270, 1.0, 1), give_way, "15"),)),
        Case("crossing from starboard, slow", "open", (Ship("crossing", by_course(300, 0.5, 1), give_way, "15"),)),
        Case("crossing from starboard, fast", "open", (Ship("crossing", by_course(240, 1.5, 1), give_way, "15"),)),
        Case("crossing from port, keeps on", "open", (Ship("crossing", by_course(90, 1.0, 1), stand_on, "17"),), quick=True),
        Case("crossing from port, gives way", "open",
             (Ship("crossing", by_course(90, 1.0, 1), stand_on, "17", gives_way_at_s=120.0),)),
        Case("overtaking", "open", (Ship("overtaken by us", by_course(0, 0.5, 1), give_way, "13"),)),
        Case("own 110 deg off the target's bow", "open",
             (Ship("crossing from port", seen_from_target(110, 0.5, 1), stand_on, "17"),)),
        Case("own 115 deg off the target's bow", "open",
             (Ship("overtaken by us", seen_from_target(115, 0.5, 1), give_way, "13"),)),
        Case("target 110 deg off the own bow", "open",
             (Ship("crossing", by_bearing(110, 1.5, 1, same_way=True), give_way, "15"),)),
        Case("target 115 deg off the own bow", "open",
             (Ship("overtaking us", by_bearing(115, 1.5, 1, same_way=True), stand_on, "17"),)),
        Case("two ships", "open", (Ship("head-on", by_course(180, 1.0, 1), give_way, "14"),
                                   Ship("crossing", by_course(250, 1.2, 2, meet_s=MEET_S + 60), give_way, "15"))),
        Case("three ships", "open", (Ship("crossing from starboard", by_course(290, 0.8, 1), give_way, "15"),
                                     Ship("crossing from port", by_course(70, 1.4, 2, meet_s=MEET_S + 40), stand_on,
                                          "17", gives_way_at_s=150.0),
                                     Ship("head-on", by_course(175, 1.0, 3, meet_s=MEET_S + 80), give_way, "14")),
             quick=True),
    ]  # fmt: skip
    for k, side in enumerate((-150.0, 150.0, -60.0)):
        out.append(Case(f"stopped vessel {abs(side):.0f} m to {'port' if side < 0 else 'starboard'}", "open",
                        (Ship("stopped", stopped(side, 1, rng), keep_clear, "not under way"),),
                        quick=k == 0))  # fmt: skip
    for status, name in STATUS_NAMES.items():
        out.append(Case(f"status {status}: {name}", "open", (_status_ship(status, rng),), quick=status == 2))
    out += [
        Case("channel: head-on", "confined", (Ship("head-on", by_course(180, 1.0, 1), give_way, "14"),), quick=True),
        Case("channel: overtaking", "confined", (Ship("overtaken by us", by_course(0, 0.5, 1), give_way, "13"),)),
        Case("channel: vessel at anchor", "confined",
             (Ship("at anchor", stopped(-100.0, 1, rng, nav_status=1), keep_clear, "not under way"),)),
    ]  # fmt: skip
    return out


def _status_ship(status: int, rng: np.random.Generator) -> Ship:
    """A target of the status: not under way ahead by the route; restricted ones and a sailing vessel
    crossing from port (the own ship keeps out of their way, rule 18); the others from starboard."""
    label = STATUS_NAMES[status]
    if status in (1, 5, 6):
        return Ship(label, stopped(-120.0, 1, rng, nav_status=status), "keep_clear", "not under way")
    if status in (2, 3, 4, 7, 8):
        ratio = 0.8 if status == 8 else 0.5
        return Ship(label, replace(by_course(90, ratio, 1), nav_status=status), "keep_clear", "18")
    return Ship(label, replace(by_course(270, 1.0, 1), nav_status=status), "give_way", "15")


def setup(case: Case, budget_s: float) -> EncounterSetup:
    area = OPEN_WATER if case.water == "open" else CHANNEL
    targets = [
        SimTarget(s.vessel, None if s.gives_way_at_s is None else GiveWay(s.gives_way_at_s))
        for s in case.ships
    ]
    route = np.array([[0.0, 0.0], [0.0, ROUTE_LENGTH_M]])
    planner = replace(DEFAULTS, search=replace(DEFAULTS.search, time_budget_s=budget_s))
    return EncounterSetup(area, OWN, route, targets, MEET_S + AFTER_MEETING_S, planner)


# ---- the scoring -------------------------------------------------------------------------------------
def _escalated(run: EncounterRun, mmsi: int, until_s: float) -> bool:
    """A rule-17 action for the target published before its closest point, by its encounter name."""
    for event in run.events:
        if event.time_s > until_s:
            break
        names = [
            event.status,
            event.encounter if event.target_mmsi == mmsi else "",
            event.encounters.get(mmsi, ""),
        ]
        if any(name in ESCALATION_NAMES for name in names):
            return True
    return False


def score(ship: Ship, outcome: TargetOutcome, run: EncounterRun, obliged: bool) -> dict[str, bool]:
    """Each criterion that applies to the target: True where the own ship met it. `obliged`: the own
    ship must keep out of the way of another target of the case (then it may not keep its course)."""
    action = run.first_action
    acted_before_cpa = action is not None and action.time_s < outcome.cpa_time_s
    checks = {"outside comfort zone": not outcome.entered_zone}
    if ship.expected in ("give_way", "keep_clear"):
        checks["8: action taken" if ship.rule == "not under way" else "16: action taken"] = acted_before_cpa
        checks["8(b): readily apparent"] = acted_before_cpa and action.size_deg >= READILY_APPARENT_DEG
    if ship.rule in ("14", "14(c)"):
        checks["14: starboard alteration"] = acted_before_cpa and action.direction == "starboard"
        checks["14: port to port"] = outcome.passing == "port-to-port"
    if ship.rule == "15":
        checks["15: starboard alteration"] = acted_before_cpa and action.direction == "starboard"
        ahead = outcome.crossed_ahead_m
        checks["15: not ahead"] = ahead is None or not (0.0 <= ahead <= COLREGS.crossing_ahead_limit_m)
    if ship.expected == "stand_on":
        if ship.gives_way_at_s is None:
            checks["17(a)(ii)/(b): escalation"] = _escalated(run, ship.vessel.mmsi, outcome.cpa_time_s)
        elif not obliged:
            checks["17(a)(i): course and speed kept"] = not acted_before_cpa
        if _on_port_side(ship.vessel):
            checks["17(c): no port alteration"] = not (acted_before_cpa and action.direction == "port")
    return checks


def _on_port_side(vessel: Vessel) -> bool:
    return vessel.east < 0.0  # the own ship starts at the origin heading north


def case_result(case: Case, budget_s: float) -> dict:
    started = time.perf_counter()
    run = simulate(setup(case, budget_s))
    wall = time.perf_counter() - started
    action = run.first_action
    targets = []
    obliged = any(ship.expected != "stand_on" for ship in case.ships)
    for ship, outcome in zip(case.ships, run.outcomes, strict=True):
        seen = sorted({e.encounters[outcome.mmsi] for e in run.events if outcome.mmsi in e.encounters})
        targets.append({
            "label": ship.label, "mmsi": outcome.mmsi, "expected": ship.expected, "rule": ship.rule,
            "speed_ratio": round(ship.speed_ratio, 3), "nav_status": ship.vessel.nav_status,
            "course_deg": round(math.degrees(ship.vessel.course), 2), "gives_way_at_s": ship.gives_way_at_s,
            "encounters_published": seen, "cpa_m": outcome.cpa_m, "cpa_time_s": outcome.cpa_time_s,
            "zone_ratio": outcome.zone_ratio, "zone_entered": outcome.entered_zone,
            "beyond_preferred_cpa": outcome.cpa_m >= PREFERRED_CPA_M, "passing": outcome.passing,
            "crossed_ahead_m": outcome.crossed_ahead_m,
            "escalation": _escalated(run, outcome.mmsi, outcome.cpa_time_s),
            "checks": score(ship, outcome, run, obliged),
        })  # fmt: skip
    statuses: dict[str, int] = {}
    for event in run.events:
        statuses[event.status] = statuses.get(event.status, 0) + 1
    times = run.planning_times_s
    return {
        "name": case.name, "water": case.water, "targets": targets,
        "first_action": None if action is None else {"time_s": action.time_s, "direction": action.direction,
                                                     "size_deg": action.size_deg},
        "statuses": statuses, "plans": len(times),
        "planning_time_s": _percentiles(times), "planning_times_s": [round(t, 4) for t in times],
        "grounded_s": len(run.grounded_s) * 1.0, "wall_time_s": wall,
    }  # fmt: skip


def _percentiles(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"p50": None, "p99": None}
    return {"p50": float(np.percentile(values, 50)), "p99": float(np.percentile(values, 99))}


def summary(results: list[dict]) -> dict:
    targets = [t for r in results for t in r["targets"]]
    checks: dict[str, list[bool]] = {}
    for t in targets:
        for name, passed in t["checks"].items():
            checks.setdefault(name, []).append(passed)
    give_way = [(r, t) for r in results for t in r["targets"] if t["expected"] == "give_way"]
    port_first = sum(1 for r, _ in give_way if r["first_action"] and r["first_action"]["direction"] == "port")
    side_checks = ("14: port to port", "15: not ahead")
    all_times = [t for r in results for t in r["planning_times_s"]]
    return {
        "cases": len(results), "targets": len(targets),
        "comfort_zone_entries": sum(t["zone_entered"] for t in targets),
        "inside_preferred_cpa": sum(not t["beyond_preferred_cpa"] for t in targets),
        "wrong_sides": sum(not t["checks"][c] for t in targets for c in side_checks if c in t["checks"]),
        "first_alteration_to_port_as_give_way": port_first,
        "escalations_needed": sum("17(a)(ii)/(b): escalation" in t["checks"] for t in targets),
        "escalations_seen": sum(t["checks"].get("17(a)(ii)/(b): escalation", False) for t in targets),
        "cases_grounded": sum(r["grounded_s"] > 0 for r in results),
        "criteria": {name: {"passed": sum(v), "of": len(v)} for name, v in checks.items()},
        "compliance": sum(map(sum, checks.values())) / max(1, sum(map(len, checks.values()))),
        "planning_time_s": _percentiles(all_times),
    }  # fmt: skip


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the small subset (under a minute)")
    parser.add_argument(
        "--only", metavar="TEXT", help="only the cases whose name contains TEXT (not recorded)"
    )
    args = parser.parse_args()
    started = time.perf_counter()
    chosen = [c for c in cases() if (c.quick or not args.quick) and (args.only or "") in c.name]
    budget_s = QUICK_BUDGET_S if args.quick else BUDGET_S
    results = []
    for case in chosen:
        result = case_result(case, budget_s)
        results.append(result)
        print(f"bench_encounters: {case.name}: {_line(result)}", file=sys.stderr, flush=True)
    report = {
        "quick": args.quick, "budget_s": budget_s, "preferred_cpa_m": PREFERRED_CPA_M,
        "readily_apparent_deg": READILY_APPARENT_DEG, "meet_s": MEET_S, "own_speed_m_s": OWN_SPEED,
        "own_length_m": OWN.length, "target_length_m": TARGET_LENGTH_M, "channel_width_m": CHANNEL_WIDTH_M,
        "load_average_at_start": os.getloadavg()[0], "summary": summary(results), "cases": results,
        "wall_time_s": time.perf_counter() - started,
    }  # fmt: skip
    print(json.dumps(report["summary"], indent=1))
    if args.only:
        return 0
    out = QUICK_RESULT if args.quick else RESULT
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1) + "\n")
    return 0


def _line(result: dict) -> str:
    action = result["first_action"]
    moves = (
        "no action"
        if action is None
        else f"acts at {action['time_s']:.0f} s, {action['direction']} {action['size_deg']:.0f} deg"
    )
    cpas = ", ".join(
        f"CPA {t['cpa_m']:.0f} m (zone {t['zone_ratio']:.2f}, {t['passing']})" for t in result["targets"]
    )
    failed = [f"{t['mmsi']} {n}" for t in result["targets"] for n, ok in t["checks"].items() if not ok]
    return f"{moves}; {cpas}; failed: {', '.join(failed) or 'none'}"


if __name__ == "__main__":
    sys.exit(main())
