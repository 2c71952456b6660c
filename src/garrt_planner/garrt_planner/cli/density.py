"""`garrt density`: historical AIS -> normalised kernel density grid (npz), optionally the paper's Fig. 3.

Prints one JSON object: what was read, what each filter kept, the grid and the timings.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from garrt_ais_sim.ais_records import KNOT_M_S
from garrt_enc.errors import InputError
from garrt_planner.density.build import BANDWIDTH_SELECTORS, SOG_MAX_KN, SOG_MIN_KN, DensityParams
from garrt_planner.density.grid import inputs_key


def register(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "inputs", nargs="+", metavar="AIS_FILE", help="NMEA (.gz), DMA/MarineCadastre CSV, Parquet, bag"
    )
    parser.add_argument("--bbox", nargs=4, type=float, required=True, metavar=("LON_MIN", "LAT_MIN", "LON_MAX", "LAT_MAX"),
                        help="region R in degrees")  # fmt: skip
    parser.add_argument(
        "--min-draught", type=float, default=0.0, metavar="D", help="draught D [m] (default 0)"
    )
    parser.add_argument(
        "--sog-min", type=float, default=SOG_MIN_KN, metavar="KN", help="default 0.5 kn (paper)"
    )
    parser.add_argument(
        "--sog-max", type=float, default=SOG_MAX_KN, metavar="KN", help="default 50 kn (paper)"
    )
    parser.add_argument("--bandwidth", nargs="+", default=["100"], metavar="M",
                        help=f"h [m], or H_NORTH H_EAST [m], or one of {', '.join(BANDWIDTH_SELECTORS)} (default 100)")  # fmt: skip
    parser.add_argument(
        "--resolution", type=float, default=25.0, metavar="M", help="cell size [m] (default 25)"
    )
    parser.add_argument("--origin", nargs=2, type=float, metavar=("LAT", "LON"),
                        help="origin of the chart's local frame (default: bbox centre, as garrt chart uses)")  # fmt: skip
    parser.add_argument("--out", type=Path, required=True, metavar="GRID.npz")
    parser.add_argument(
        "--plot", type=Path, metavar="OUT.png", help="Fig. 3: densities for draughts 0, D/2, D"
    )
    parser.add_argument(
        "--chart", nargs="+", type=Path, metavar="CELL", help="chart cell(s) drawn under the plot"
    )
    parser.add_argument("--engine", choices=("numpy", "dask"), default="numpy")
    parser.add_argument(
        "--scheduler", metavar="ADDR", help="dask.distributed scheduler (default: a LocalCluster)"
    )


def _bandwidth(values: list[str]) -> float | tuple[float, float] | str:
    if len(values) == 1 and values[0] in BANDWIDTH_SELECTORS:
        return values[0]
    try:
        numbers = [float(v) for v in values]
    except ValueError as error:
        raise InputError(f"--bandwidth takes metres or one of {BANDWIDTH_SELECTORS}, got {values}") from error
    if len(numbers) == 1:
        return numbers[0]
    if len(numbers) == 2:
        return (numbers[0], numbers[1])
    raise InputError(f"--bandwidth takes one or two values (H_NORTH H_EAST), got {len(numbers)}")


def _refuse_overwriting_inputs(outputs: list[Path | None], inputs: list[Path]) -> None:
    resolved = {p.resolve() for p in inputs}
    for out in outputs:
        if out is not None and out.resolve() in resolved:
            raise InputError(f"refusing to overwrite the input file {out}")


def _plot_draughts(min_draught: float) -> list[float]:
    return [0.0, 0.5 * min_draught, min_draught] if min_draught > 0 else [0.0]


def run(args: argparse.Namespace) -> int:
    inputs = [Path(p) for p in args.inputs]
    _refuse_overwriting_inputs([args.out, args.plot], inputs + list(args.chart or []))
    params = DensityParams(
        bbox_deg=tuple(args.bbox),
        sog_min_m_s=args.sog_min * KNOT_M_S,
        sog_max_m_s=args.sog_max * KNOT_M_S,
        min_draught_m=args.min_draught,
        bandwidth_m=_bandwidth(args.bandwidth),
        resolution_m=args.resolution,
        origin_deg=tuple(args.origin) if args.origin else None,
    )
    draughts = _plot_draughts(args.min_draught) if args.plot else [args.min_draught]
    variants = [DensityParams(**{**params.as_dict(), "min_draught_m": d}) for d in draughts]
    start = time.perf_counter()
    print(f"garrt density: reading {len(inputs)} file(s), engine {args.engine}", file=sys.stderr)
    if args.engine == "dask":
        from garrt_planner.density.dask_engine import build_density_grids_dask

        grids, report = build_density_grids_dask(inputs, variants, scheduler=args.scheduler)
        positions = None
    else:
        grids, report, positions = _build_numpy(inputs, variants)
    grid = grids[draughts.index(args.min_draught)]
    grid.metadata["inputs_key"] = inputs_key(inputs, variants[draughts.index(args.min_draught)].as_dict())
    grid.save_npz(args.out)
    timings = dict(report["timings_s"])
    if args.plot:
        plot_start = time.perf_counter()
        _plot(grids, args, positions)
        timings["plot"] = time.perf_counter() - plot_start
    timings["total"] = time.perf_counter() - start
    summary = report["summary"]
    result = {
        "inputs": [str(p) for p in inputs],
        "messages": summary["messages"],
        "positions": summary["positions"],
        "vessels": summary["vessels"],
        "garbled": summary["garbled"],
        "static_reports": summary["static_reports"],
        "kept": report["kept"][draughts.index(args.min_draught)],
        "grid_shape": list(grid.values.shape),
        "resolution_m": grid.resolution_m,
        "bandwidth_m": [grid.bandwidth_north_m, grid.bandwidth_east_m],
        "origin_deg": [grid.origin_lat, grid.origin_lon],
        "min_draught_m": grid.min_draught_m,
        "engine": args.engine,
        "out": str(args.out),
        "plot": str(args.plot) if args.plot else None,
        "timings_s": {k: round(v, 4) for k, v in timings.items()},
    }
    print(json.dumps(result))
    return 0


def _build_numpy(inputs: list[Path], variants: list[DensityParams]):
    from garrt_ais_sim.ais_readers import read_ais
    from garrt_planner.density.build import build_density_grid, filter_records, frame_for

    start = time.perf_counter()
    records, summary = read_ais(inputs)
    timings = {"read": time.perf_counter() - start, "kde": 0.0, "filter_project": 0.0}
    grids, kept = [], []
    for params in variants:
        grid, report = build_density_grid(records, params)
        grids.append(grid)
        kept.append(report["kept"])
        for name, value in report["timings_s"].items():
            timings[name] += value
    base = variants[0]
    everyone = filter_records(records, base.bbox_deg, (base.sog_min_m_s, base.sog_max_m_s), 0.0).records
    positions = frame_for(base).to_local(everyone.lon, everyone.lat)
    return grids, {"summary": summary.as_dict(), "kept": kept, "timings_s": timings}, positions


def _plot(grids, args: argparse.Namespace, positions) -> None:
    from garrt_planner.density.plot import plot_draught_densities

    chart = None
    if args.chart:
        from garrt_enc.chart_reader import read_charts

        chart = read_charts(args.chart)
    names = ", ".join(p.name for p in map(Path, args.inputs[:3])) + (" ..." if len(args.inputs) > 3 else "")
    plot_draught_densities(
        grids, args.plot, positions, chart, title=f"Collective navigation experience: {names}"
    )
