"""Fig. 5 and Table 1 from bench/results/sampling.json: seconds to draw n valid samples, rejection vs
triangulation, mean with 3-sigma bands over the Monte Carlo runs, for two regions of the chart."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from figure_inputs import FIGURES_DIR, checked_png, load_result, progress  # noqa: E402

SCHEMES = {"rejection": ("Rej.", "--"), "triangulation": ("Tri.", "-")}
REPORTED_COUNTS = (1_000, 10_000, 100_000, 1_000_000)


def _band(ax, counts, stats: dict, sigma: float, colour: str, style: str, label: str) -> None:
    mean, std = np.asarray(stats["mean_s"]), np.asarray(stats["std_s"])
    low = np.maximum(mean - sigma * std, np.asarray(stats["min_s"]))  # a log axis cannot show <= 0
    ax.plot(counts, mean, style, color=colour, marker=".", label=label)
    ax.fill_between(counts, low, mean + sigma * std, color=colour, alpha=0.15, linewidth=0)


def plot(result: dict, path: Path) -> Path:
    sigma = result["sigma_band"]
    fig, (ax, ax_ratio) = plt.subplots(1, 2, figsize=(12, 4.8), layout="constrained")
    for k, (name, region) in enumerate(result["regions"].items()):
        colour = f"C{k}"
        counts = region["sampling"]["counts"]
        for scheme, (short, style) in SCHEMES.items():
            label = f"{short} {name} (area ratio {region['area_ratio']:.4f})"
            _band(ax, counts, region["sampling"][scheme], sigma, colour, style, label)
        ax_ratio.plot(counts, region["sampling"]["speedup"], "-", color=colour, marker=".",
                      label=f"{name}, vectorised batches")  # fmt: skip
        single = region["single_draws"]
        ax_ratio.plot(single["counts"], single["speedup"], ":", color=colour, marker="x",
                      label=f"{name}, one sample per call")  # fmt: skip
    ax.set(xscale="log", yscale="log", xlabel="valid samples n [-]", ylabel="computation time (CPU) [s]",
           title=f"Time to draw n valid samples, mean and {sigma:g} sigma band ({result['runs']} runs)")  # fmt: skip
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax_ratio.axhline(1.0, color="grey", lw=0.8)
    ax_ratio.set(xscale="log", xlabel="valid samples n [-]", ylabel="speed-up, rejection / triangulation [-]",
                 title="Speed-up of the triangulation sampler (ratio of mean CPU times)")  # fmt: skip
    ax_ratio.grid(True, which="both", alpha=0.3)
    ax_ratio.legend(fontsize=8)
    fig.suptitle(f"{result['cell']}, D = {result['draught_m']:g} m + {result['clearance_m']:g} m clearance")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return checked_png(path)


def _at(sampling: dict, key: str, n: int) -> float | None:
    return sampling[key][sampling["counts"].index(n)] if n in sampling["counts"] else None


def summary(result: dict) -> dict:
    regions = {}
    for name, region in result["regions"].items():
        s = region["sampling"]
        regions[name] = {
            "label": region["label"],
            "geofilter": region["geofilter"],
            "area_ratio": region["area_ratio"],
            "area_km2": region["area_km2"],
            "vertices_unsimplified": region["vertices_unsimplified"],
            "vertices": region["vertices"],
            "triangles": region["triangles"],
            "configure_s": {
                clock: {
                    scheme: {k: v[k] for k in ("mean", "std", "median", "runs")}
                    for scheme, v in schemes.items()
                }
                for clock, schemes in region["configure_s"].items()
            },
            "speedup": {str(n): _at(s, "speedup", n) for n in REPORTED_COUNTS},
            "speedup_median": {
                str(n): _at(s, "speedup_median", n) for n in REPORTED_COUNTS if "speedup_median" in s
            },
            "rate_per_s_at_max_n": {scheme: s["counts"][-1] / s[scheme]["mean_s"][-1] for scheme in SCHEMES},
            "single_draw_speedup": dict(
                zip(
                    map(str, region["single_draws"]["counts"]), region["single_draws"]["speedup"], strict=True
                )
            ),
            "valid_fraction": region["valid_fraction"],
        }
    return {
        **{k: result[k] for k in ("cell", "draught_m", "clearance_m", "simplify_m", "runs")},
        "regions": regions,
        "paper": result["paper"],
        "machine": result["machine"],
        "bench_total_s": result["total_s"],
    }


def make(out_dir: Path = FIGURES_DIR) -> dict:
    result = load_result("sampling")
    if result is None:
        return {"missing": "bench/results/sampling.json (run bench/bench_sampling.py)"}
    progress("Fig. 5: sampling performance")
    out_dir.mkdir(parents=True, exist_ok=True)
    return {"figure": plot(result, out_dir / "fig5_sampling.png").name, **summary(result)}


if __name__ == "__main__":
    print(json.dumps(make(), indent=1))
