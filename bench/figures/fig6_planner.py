"""Planner convergence from bench/results/planner.json: cost / exact optimum vs planning time for
w1 = 0 (this RRT* beside OMPL's RRTstar and InformedRRTstar), and iterations per second."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from figure_inputs import FIGURES_DIR, checked_png, load_result, progress  # noqa: E402


def _curve(ratios: dict[str, float]) -> tuple[list[float], list[float]]:
    times = sorted(ratios, key=float)
    return [float(t) for t in times], [ratios[t] for t in times]


def curves(result: dict) -> dict[str, dict[str, float]]:
    """Label -> {time: median cost ratio} of every planner in the benchmark."""
    out = {}
    own = result.get("convergence_w1_0", {})
    if "cost_ratio_median" in own:
        out["GARRT RRT* (median)"] = own["cost_ratio_median"]
    if "cost_ratio_max" in own:
        out["GARRT RRT* (worst run)"] = own["cost_ratio_max"]
    for name, ompl in result.get("ompl", {}).items():
        if isinstance(ompl, dict) and "cost_ratio_median" in ompl:
            out[f"OMPL {name} (median)"] = ompl["cost_ratio_median"]
    return out


def plot(result: dict, path: Path) -> Path:
    fig, (ax, ax_rate) = plt.subplots(1, 2, figsize=(12, 4.6), layout="constrained")
    for k, (label, ratios) in enumerate(curves(result).items()):
        t, r = _curve(ratios)
        ax.plot(t, r, ":" if "worst" in label else "-", marker="o", color=f"C{k}", label=label)
    ax.axhline(1.0, color="grey", lw=0.8, label="exact optimum (visibility graph)")
    optimum = result.get("problem", {}).get("optimum_m")
    ax.set(xscale="log", xlabel="planning time [s]", ylabel="path cost / exact optimum [-]",
           title=f"Convergence with w1 = 0 (optimum {optimum / 1000:.2f} km)" if optimum else "Convergence, w1 = 0")  # fmt: skip
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    rates = {
        name: r["iterations_per_s"] for name, r in result.get("rates", {}).items() if "iterations_per_s" in r
    }
    ax_rate.barh(list(rates), list(rates.values()), color="C0")
    for y, value in enumerate(rates.values()):
        ax_rate.text(value, y, f" {value:,.0f}", va="center", fontsize=8)
    ax_rate.set(xlabel="iterations per second [1/s]", title="RRT* iterations per second")
    ax_rate.invert_yaxis()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return checked_png(path)


def make(out_dir: Path = FIGURES_DIR) -> dict:
    result = load_result("planner")
    if result is None:
        return {"missing": "bench/results/planner.json (bench/bench_planner.py has not been run)"}
    progress("planner convergence")
    out_dir.mkdir(parents=True, exist_ok=True)
    return {
        "figure": plot(result, out_dir / "fig6_planner.png").name,
        "problem": result.get("problem"),
        "curves": curves(result),
        "first_solution_s": result.get("convergence_w1_0", {}).get("first_solution_s"),
        "ompl_paths_inside_water": {
            n: o.get("paths_inside_water") for n, o in result.get("ompl", {}).items() if isinstance(o, dict)
        },  # fmt: skip
        "rates": result.get("rates"),
        "samplers_uninformed": result.get("samplers_uninformed"),
        "wall_time_s": result.get("wall_time_s"),
    }


if __name__ == "__main__":
    print(json.dumps(make(), indent=1))
