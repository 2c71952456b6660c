"""The live budget from bench/results/live_budget.json: w1 = 1 plans' cost / converged reference against
the time budget for the paper's RRT*, the planner before the navigation-mesh guide and after it, on
each scenario; and w1 = 0 in the winding channel beside OMPL's planners."""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from figure_inputs import FIGURES_DIR, checked_png, load_result, progress  # noqa: E402

PLANNERS = {"paper": "paper's RRT* (Algorithm 1)", "before": "before the guide", "after": "with the guide"}
NO_PATH_AT = 1.32  # where a budget without any path is drawn
Y_LIMITS = (0.98, 1.35)
CASE_TITLES = {
    "head_on": "head-on, with its target",
    "head_on_no_targets": "head-on, no target",
    "overtaking": "overtaking, with its target",
    "overtaking_no_targets": "overtaking, no target",
    "winding": "winding channel",
}


def _series(summary: dict, key: str) -> tuple[list[float], list[float]]:
    budgets = sorted(summary, key=float)
    values = [summary[b][key] for b in budgets]
    return [float(b) for b in budgets], [NO_PATH_AT if v is None or not math.isfinite(v) else min(v, NO_PATH_AT)
                                          for v in values]  # fmt: skip


def _case_panel(ax, name: str, case: dict) -> None:
    summary = case["convergence"]["summary"]
    for k, (planner, label) in enumerate(PLANNERS.items()):
        t, median = _series(summary[planner], "ratio_median")
        _, worst = _series(summary[planner], "ratio_worst")
        ax.plot(t, median, "-o", color=f"C{k}", ms=4, label=f"{label}, median")
        ax.plot(t, worst, ":", color=f"C{k}", lw=1.0, label=f"{label}, worst seed")
    ref = case["reference"]
    ax.axhline(1.0, color="grey", lw=0.8)
    ax.axhspan(Y_LIMITS[0], 1.02, color="C2", alpha=0.08)
    ax.text(0.1, NO_PATH_AT, "no path", fontsize=7, va="bottom", color="grey")
    ax.set(
        xscale="log",
        ylim=Y_LIMITS,
        title=f"{CASE_TITLES.get(name, name)} (reference {ref['cost']:,.0f}, {ref['source']})",
    )
    ax.title.set_fontsize(9)
    ax.grid(True, which="both", alpha=0.3)


def _ompl_panel(ax, w1_zero: dict) -> None:
    curves = {f"GARRT {k.removeprefix('garrt_')}": v["cost_ratio_median"] for k, v in w1_zero.items()
              if k.startswith("garrt_")}  # fmt: skip
    curves |= {f"OMPL {k}": v["cost_ratio_median"] for k, v in w1_zero.get("ompl", {}).items()
               if isinstance(v, dict) and "cost_ratio_median" in v}  # fmt: skip
    for k, (label, ratios) in enumerate(curves.items()):
        t, r = _series({b: {"v": v} for b, v in ratios.items()}, "v")
        ax.plot(t, r, "-o" if label.startswith("GARRT") else "--s", ms=4, color=f"C{k + 3}", label=label)
    ax.axhline(1.0, color="grey", lw=0.8)
    ax.set(
        xscale="log",
        ylim=(0.995, 1.2),
        title="winding channel, w1 = 0, no turning limit: cost / exact optimum",
    )
    ax.title.set_fontsize(9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def plot(result: dict, path: Path) -> Path:
    fig, axes = plt.subplots(2, 3, figsize=(14, 7.5), layout="constrained", sharex=True)
    panels = list(axes.ravel())
    for ax, (name, case) in zip(panels, result["cases"].items(), strict=False):
        _case_panel(ax, name, case)
    panels[0].legend(fontsize=7, loc="upper right")
    if "w1_zero_winding" in result:
        _ompl_panel(panels[-1], result["w1_zero_winding"])
    for ax in axes[-1]:
        ax.set_xlabel("time budget [s]")
    for ax in axes[:, 0]:
        ax.set_ylabel("cost / reference [-]")
    fig.suptitle(
        f"w1 = 1, w2 = 1: plan cost against the converged reference ({len(result['seeds'])} seeds; "
        "shaded: within 2 %; 'no path' drawn at the top)",
        fontsize=10,
    )
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return checked_png(path)


def make(out_dir: Path = FIGURES_DIR) -> dict:
    result = load_result("live_budget")
    if result is None:
        return {"missing": "bench/results/live_budget.json (bench/bench_live_budget.py has not been run)"}
    progress("live budget")
    out_dir.mkdir(parents=True, exist_ok=True)
    cases = {name: {k: v for k, v in case.items() if k != "convergence"} | {
        "summary": case["convergence"]["summary"], "load_average_1min": case["convergence"]["load_average_1min"]}
        for name, case in result["cases"].items()}  # fmt: skip
    kept = {k: v for k, v in result.items() if k != "cases"}
    return {"figure": plot(result, out_dir / "fig8_live_budget.png").name, **kept, "cases": cases}


if __name__ == "__main__":
    print(json.dumps(make(), indent=1)[:2000])
