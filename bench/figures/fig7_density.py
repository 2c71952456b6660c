"""KDE and AIS decoding from bench/results/density.json (seconds vs AIS positions on a 1024^2 grid,
GARRT vs KDEpy, NMEA messages per second), plus KDE seconds vs grid size, measured here because the
density benchmark keeps the grid fixed."""

from __future__ import annotations

import json
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from figure_inputs import FIGURES_DIR, checked_png, load_result, progress  # noqa: E402

from garrt_planner.density.build import GridSpec, kde_grid  # noqa: E402

GRID_SIDES = (256, 512, 1024, 2048)  # cells per side of the square grid
GRID_POSITIONS = 1_000_000
GRID_RESOLUTION_M, GRID_BANDWIDTH_M = 25.0, 100.0  # the kernel spans the same cells at every size
GRID_REPEATS = 3  # best of


def grid_scaling(rng: np.random.Generator) -> dict:
    """Best-of CPU seconds of kde_grid for GRID_POSITIONS uniform positions on each square grid."""
    seconds = []
    for side in GRID_SIDES:
        spec = GridSpec(0.0, 0.0, side, side, GRID_RESOLUTION_M)
        extent = (side - 1) * GRID_RESOLUTION_M
        east, north = rng.uniform(0.0, extent, (2, GRID_POSITIONS))
        runs = []
        for _ in range(GRID_REPEATS):
            start = time.thread_time()  # CPU time: steady on a shared machine (the KDE is single-threaded)
            kde_grid(east, north, spec, (GRID_BANDWIDTH_M, GRID_BANDWIDTH_M))
            runs.append(time.thread_time() - start)
        seconds.append(min(runs))
    return {"sides": list(GRID_SIDES), "positions": GRID_POSITIONS, "resolution_m": GRID_RESOLUTION_M,
            "bandwidth_m": GRID_BANDWIDTH_M, "seconds_best": seconds,
            "ns_per_cell_at_largest": 1e9 * seconds[-1] / GRID_SIDES[-1] ** 2}  # fmt: skip


def plot(result: dict, grids: dict, path: Path) -> Path:
    fig, (ax_n, ax_g, ax_m) = plt.subplots(1, 3, figsize=(15, 4.4), layout="constrained")
    scaling = result["scaling"]
    n = np.asarray(scaling["positions"], float)
    ax_n.plot(n, scaling["seconds"], "o-", label="GARRT KDE (measured)")
    fit = scaling["fixed_s"] + scaling["ns_per_position"] * 1e-9 * n
    ax_n.plot(n, fit, "--", color="grey",
              label=f"fit {scaling['fixed_s']:.3f} s + {scaling['ns_per_position']:.0f} ns/position")  # fmt: skip
    grid = result["kde_methods"]["grid"]
    ax_n.set(xscale="log", yscale="log", xlabel="AIS positions [-]", ylabel="KDE time [s]",
             title=f"KDE time vs positions ({grid[0]}x{grid[1]} grid)")  # fmt: skip
    ax_n.legend(fontsize=8)
    cells = np.asarray(grids["sides"], float) ** 2
    ax_g.plot(cells, grids["seconds_best"], "o-", color="C1")
    ax_g.set(xscale="log", yscale="log", xlabel="grid cells [-]", ylabel="KDE CPU time [s]",
             title=f"KDE time vs grid size ({grids['positions']:,} positions)")  # fmt: skip
    methods = result["kde_methods"]["seconds_best_of_3"]
    ax_m.barh(list(methods), list(methods.values()), color=["C0", "C3", "C2"][: len(methods)])
    for y, value in enumerate(methods.values()):
        ax_m.text(value, y, f" {value:.2f} s", va="center", fontsize=8)
    ax_m.set(xlabel="seconds, best of 3 [s]",
             title=f"{result['kde_methods']['positions']:,} positions, {grid[0]}x{grid[1]} grid")  # fmt: skip
    ax_m.invert_yaxis()
    for ax in (ax_n, ax_g):
        ax.grid(True, which="both", alpha=0.3)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return checked_png(path)


def make(out_dir: Path = FIGURES_DIR) -> dict:
    result = load_result("density")
    if result is None:
        return {"missing": "bench/results/density.json (run bench/bench_density.py)"}
    progress("density: KDE time vs grid size")
    out_dir.mkdir(parents=True, exist_ok=True)
    grids = grid_scaling(np.random.default_rng(3))
    return {
        "figure": plot(result, grids, out_dir / "fig7_density.png").name,
        "scaling": result["scaling"],
        "kde_methods": {
            k: result["kde_methods"][k]
            for k in (
                "positions",
                "grid",
                "bandwidth_m",
                "seconds_best_of_3",
                "speedup_vs_kdepy",
                "accuracy_all_positions",
                "accuracy_subset",
            )
        },  # fmt: skip
        "grid_scaling": grids,
        "nmea": result["nmea"],
        "dask": result.get("dask"),
    }


if __name__ == "__main__":
    print(json.dumps(make(), indent=1))
