"""The plan plot, like the paper's Fig. 4: chart, density, paths, targets with their domains at CPA.

Data stay in metres in the local frame; axes are labelled in km.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import PathPatch  # noqa: E402

from garrt_enc.chart_plot import WATER_COLOUR, format_axes_km, polygon_path  # noqa: E402
from garrt_planner.encounter.target_domain import domain_polygon  # noqa: E402
from garrt_planner.planning.planner import PlanningProblem, PlanResult  # noqa: E402

PLOT_MARGIN_M = 1500.0  # around the own ship, goal, path and targets


def _view(problem: PlanningProblem, results: list[PlanResult]) -> tuple[float, float, float, float]:
    pts = [problem.own_ship.position, np.asarray(problem.goal)]
    pts += [t.position for t in problem.targets]
    pts += [r.points for r in results if r.points is not None]
    xy = np.vstack(pts)
    lo, hi = xy.min(axis=0) - PLOT_MARGIN_M, xy.max(axis=0) + PLOT_MARGIN_M
    return lo[0], hi[0], lo[1], hi[1]


def plot_plan(
    path: str | Path,
    problem: PlanningProblem,
    result: PlanResult,
    shortest: PlanResult | None = None,
    title: str = "",
) -> Path:
    """Write the plan figure; `shortest` is the same encounter planned with w1 = 0 (drawn dashed)."""
    fig, ax = plt.subplots(figsize=(8, 9))
    x0, x1, y0, y1 = _view(problem, [r for r in (result, shortest) if r is not None])
    depth = problem.area.draught_m + problem.area.clearance_m
    ax.add_patch(PathPatch(polygon_path(problem.area.geometry), facecolor=WATER_COLOUR, edgecolor="#2171b5",
                           lw=0.5, label=f"navigable, depth >= {depth:g} m"))  # fmt: skip
    density = problem.density
    if density is not None and hasattr(density, "values_at"):
        east, north = np.meshgrid(np.linspace(x0, x1, 300), np.linspace(y0, y1, 300))
        f = density.values_at(east.ravel(), north.ravel()).reshape(east.shape)
        mesh = ax.pcolormesh(
            east, north, np.ma.masked_less(f, 1e-3), cmap="magma_r", alpha=0.55, shading="auto"
        )
        fig.colorbar(mesh, ax=ax, shrink=0.6, label="normalised AIS density F [-]")
    for res, style, label in ((result, "-", "planned path"), (shortest, "--", "shortest path (w1 = 0)")):
        if res is not None and res.points is not None:
            ax.plot(res.points[:, 0], res.points[:, 1], style, color="k" if style == "-" else "C3", lw=1.6,
                    marker="o", ms=3, label=f"{label}: {res.length_m / 1000:.2f} km")  # fmt: skip
    times = {a.target.mmsi: max(a.tcpa_s, 0.0) for a in result.assessments}
    for i, target in enumerate(problem.targets):
        t = times.get(target.mmsi, 0.0)
        colour = f"C{(i + 1) % 10}"
        ring = np.asarray(domain_polygon(target, t).exterior.coords)
        ax.fill(ring[:, 0], ring[:, 1], color=colour, alpha=0.25)
        track = target.position_at(np.array([0.0, t]))
        ax.plot(track[:, 0], track[:, 1], ":", color=colour)
        kind = next((a.encounter.name for a in result.assessments if a.target is target), "")
        ax.plot(
            *target.position,
            ">",
            color=colour,
            ms=7,
            label=f"target {target.mmsi} {kind} (domain at CPA {t:.0f} s)",
        )
    own = problem.own_ship
    ax.plot(own.east, own.north, "s", color="C0", ms=8, label="own ship start")
    ax.plot(*problem.goal, "*", color="C2", ms=12, label="goal")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    format_axes_km(ax)
    ax.set_title(title or f"{result.status.name}: cost {result.cost:.0f}, {result.iterations} iterations")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=2, fontsize=7)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path
