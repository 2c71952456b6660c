"""A small run of bench/verify_random_queries.py: random queries on the real Chesapeake chart, each
plan's swept track verified against the unsimplified chart, target domains, COLREGs sides and turns,
and sailed by the simulated own ship: no violation, no grounding."""

from __future__ import annotations

import importlib.util
import json

from data_paths import CHESAPEAKE_CELL, REPO, shared_data

BENCH = REPO / "bench" / "verify_random_queries.py"
QUERIES = 40
# the worst stray bench/bench_allowance.py measured on any manoeuvre, in allowances (an S-bend's)
WORST_MEASURED_STRAY = max(
    json.loads((REPO / "bench" / "results" / "allowance.json").read_text())["worst_ratio"].values()
)
QUICK_SEARCH = {"time_budget_s": 0.5, "max_iterations": 3000, "step_m": 300.0}


def _bench_module():
    spec = importlib.util.spec_from_file_location("verify_random_queries", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_random_queries_on_the_real_chart_have_no_violation():
    shared_data(CHESAPEAKE_CELL)
    bench = _bench_module()
    summary = bench.run_queries(bench.build_areas(), QUERIES, seed=7, progress=False, search=QUICK_SEARCH)
    assert summary["violations"] == 0, summary["violation_examples"]
    assert summary["simulated_groundings"] == 0, summary["simulated_examples"]
    # Consecutive turns stray beyond the single-turn allowance (docs/verifier.md, measured with the
    # simulated ship on S-bends: up to 2.52 times it); the ship's hull stays in the water.
    assert summary["largest_deviation_over_allowance"] <= WORST_MEASURED_STRAY, summary["simulated_examples"]
    assert sum(summary["statuses"].values()) == QUERIES
    assert summary["verified_plans"] >= QUERIES // 2, summary["statuses"]  # most queries give a path
    assert summary["queries_with_a_target_at_risk"] > 0
