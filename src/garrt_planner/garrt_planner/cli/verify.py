"""`garrt verify SCENARIO.yaml PLAN.json`: exit 0 when the plan is clean, 1 with its violations listed."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from garrt_enc.errors import InputError
from garrt_planner.planning.scenario import load_scenario
from garrt_planner.planning.verify import verify_plan


def register(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", type=Path, help="scenario YAML the plan was made for")
    parser.add_argument("plan", type=Path, help="PLAN.json written by `garrt plan --out`")


def run(args: argparse.Namespace) -> int:
    scenario = load_scenario(args.scenario)
    try:
        plan = json.loads(args.plan.read_text())
    except OSError as error:
        raise InputError(f"cannot read plan {args.plan}: {error.strerror or error}") from error
    except json.JSONDecodeError as error:
        raise InputError(f"{args.plan}: not valid JSON: {error}") from error
    if not isinstance(plan, dict) or not isinstance(plan.get("waypoints", []), list):
        raise InputError(f"{args.plan}: not a PLAN.json document (needs 'status' and 'waypoints')")
    print(f"garrt verify: rebuilding the unsimplified navigable area of {scenario.name} ...", file=sys.stderr)
    violations = verify_plan(scenario, plan)
    for v in violations:
        print(f"violation: {v}")
    legs = max(len(plan.get("waypoints") or []) - 1, 0)
    print(f"garrt verify: {len(violations)} violation(s) in {legs} leg(s)", file=sys.stderr)
    return 1 if violations else 0
