"""Generate docs/results.md: run the figure scripts of bench/figures/ and read bench/results/*.json.

Every number in the document comes from this run (the figure scripts) or from the benchmark JSON
files it reads; nothing is typed in by hand except the paper's own numbers, named as such. The
figure numbers are written to bench/results/figures.json. Run after `make bench` (`make results`);
`--document-only NAME...` rewrites the document from figures.json and the benchmark results as they are,
without running the figure scripts, after the benchmarks NAME... (e.g. `encounters`) were run again.
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
import traceback
from datetime import UTC, datetime
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "bench" / "figures"))
sys.path.insert(0, str(REPO / "bench"))

import fig2_chart  # noqa: E402
import fig3_densities  # noqa: E402
import fig3_real_ais  # noqa: E402
import fig4_encounters  # noqa: E402
import fig5_sampling  # noqa: E402
import fig6_planner  # noqa: E402
import fig7_density  # noqa: E402
import fig8_live_budget  # noqa: E402
import figure_inputs  # noqa: E402  (puts the core packages on sys.path)
import matplotlib  # noqa: E402
import numpy as np  # noqa: E402
import scipy  # noqa: E402
import shapely  # noqa: E402
from machine_info import cpu_model  # noqa: E402
from results_markdown import write_results  # noqa: E402

FIGURE_SCRIPTS = {
    "fig2_chart": fig2_chart,
    "fig3_densities": fig3_densities,
    "fig3_real_ais": fig3_real_ais,
    "fig4_encounters": fig4_encounters,
    "fig5_sampling": fig5_sampling,
    "fig6_planner": fig6_planner,
    "fig7_density": fig7_density,
    "fig8_live_budget": fig8_live_budget,
}
BENCH_RESULTS = ("chart", "density", "sampling", "planner", "live_budget", "encounters", "busy_waters")


def machine() -> dict:
    return {
        "nproc": len(os.sched_getaffinity(0)),
        "cpu_count": os.cpu_count(),
        "cpu_model": cpu_model(),
        "memory_gb": round(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30, 1),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "shapely": shapely.__version__,
        "matplotlib": matplotlib.__version__,
        "load_average_1min": os.getloadavg()[0],
    }


def bench_files() -> dict[str, dict]:
    """Modification time (UTC) of each benchmark result, or None when it is missing."""
    out = {}
    for name in BENCH_RESULTS:
        path = figure_inputs.RESULTS_DIR / f"{name}.json"
        out[name] = (
            datetime.fromtimestamp(path.stat().st_mtime, UTC).strftime("%Y-%m-%d %H:%M UTC")
            if path.is_file()
            else None
        )
    return out


def run_figures() -> tuple[dict, dict, list[str]]:
    results, seconds, failed = {}, {}, []
    for name, module in FIGURE_SCRIPTS.items():
        start = time.perf_counter()
        try:
            results[name] = module.make(figure_inputs.FIGURES_DIR)
        except Exception as error:  # a failed figure is reported in the document, the others still run
            traceback.print_exc()
            results[name] = {"error": f"{type(error).__name__}: {error}"}
            failed.append(name)
        seconds[name] = time.perf_counter() - start
        figure_inputs.progress(f"{name}: {seconds[name]:.1f} s")
    return results, seconds, failed


def rewrite_document(rerun: list[str]) -> int:
    """docs/results.md again from the figure numbers of the last run (figures.json) and the benchmark
    results as they are now, without running the figure scripts: after the benchmarks named in `rerun`
    were run again (their times are their files' times, the others' those figures.json recorded)."""
    stored = figure_inputs.RESULTS_DIR / "figures.json"
    unknown = sorted(set(rerun) - set(BENCH_RESULTS))
    if unknown or not stored.is_file():
        problem = f"unknown benchmarks {unknown}" if unknown else f"{stored.relative_to(REPO)} is missing"
        print(f"{problem}: --document-only takes names of {BENCH_RESULTS}", file=sys.stderr)
        return 1
    report = json.loads(stored.read_text())
    current = bench_files()
    report["bench_results"] = {name: current[name] if name in rerun else report["bench_results"].get(name)
                               for name in BENCH_RESULTS}  # fmt: skip
    document = REPO / "docs" / "results.md"
    write_results(document, report, {name: figure_inputs.load_result(name) for name in BENCH_RESULTS})
    print(f"wrote {document.relative_to(REPO)} from {stored.relative_to(REPO)}")
    return 0


def main() -> int:
    if sys.argv[1:2] == ["--document-only"]:
        return rewrite_document(sys.argv[2:])
    start = time.perf_counter()
    generated = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    info = machine()
    figures, seconds, failed = run_figures()
    report = {
        "generated_utc": generated,
        "machine": info,
        "bench_results": bench_files(),
        "figures": figures,
        "seconds": {**seconds, "total": time.perf_counter() - start},
    }
    out = figure_inputs.RESULTS_DIR / "figures.json"
    out.write_text(json.dumps(report, indent=1, default=float) + "\n")
    document = REPO / "docs" / "results.md"
    write_results(document, report, {name: figure_inputs.load_result(name) for name in BENCH_RESULTS})
    print(
        f"wrote {out.relative_to(REPO)} and {document.relative_to(REPO)} in {report['seconds']['total']:.0f} s"
    )
    if failed:
        print(f"failed figures: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
