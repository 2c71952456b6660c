"""`garrt chart`: a chart -> the navigable area for one draught, as one JSON summary on stdout.

Optionally writes the area as GeoJSON (WGS84 lon/lat) and the paper's Fig. 2 as a PNG.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import shapely

from garrt_enc.area_builder import DEFAULT_HAZARD_BUFFER_M, build_navigable_area
from garrt_enc.chart_reader import read_charts
from garrt_enc.errors import InputError
from garrt_enc.geofilter import geofilter_polygon
from garrt_enc.navigable_area import NavigableArea
from garrt_enc.synthetic_chart import default_chart_path


def register(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "cells",
        nargs="*",
        metavar="CELL",
        help="S-57 cell (.000, updates .001... beside it), GeoPackage or GeoJSON",
    )
    parser.add_argument("--synthetic", action="store_true", help="use the embedded synthetic strait chart")
    parser.add_argument("--draught", type=float, required=True, metavar="D", help="own-ship draught [m]")
    parser.add_argument("--clearance", type=float, default=0.0, metavar="C", help="under-keel clearance [m]")
    parser.add_argument(
        "--geofilter",
        type=float,
        nargs=4,
        metavar=("LON_MIN", "LAT_MIN", "LON_MAX", "LAT_MAX"),
        help="keep only this lon/lat box [deg]",
    )
    parser.add_argument(
        "--simplify", type=float, default=0.0, metavar="M", help="simplification tolerance [m]"
    )
    parser.add_argument(
        "--hazard-buffer",
        type=float,
        default=DEFAULT_HAZARD_BUFFER_M,
        metavar="M",
        help=f"keep-off distance around hazards [m] (default {DEFAULT_HAZARD_BUFFER_M:g})",
    )
    parser.add_argument("--depth-attribute", default="DRVAL1", help="depth field of non-S-57 depth polygons")
    parser.add_argument(
        "--origin", type=float, nargs=2, metavar=("LAT", "LON"), help="local frame origin [deg]"
    )
    parser.add_argument("--geojson", type=Path, metavar="OUT", help="write the navigable area (WGS84) here")
    parser.add_argument("--plot", type=Path, metavar="OUT.png", help="draw chart, contours and triangulation")


def run(args: argparse.Namespace) -> int:
    paths = [Path(p) for p in args.cells]
    if args.synthetic:
        paths.append(default_chart_path())
    if not paths:
        raise InputError("give at least one CELL or --synthetic")
    for out in (args.geojson, args.plot):
        _refuse_overwriting_inputs(out, paths)

    start = time.perf_counter()
    chart = read_charts(paths, depth_attribute=args.depth_attribute)
    read_s = time.perf_counter() - start
    region = geofilter_polygon(args.geofilter) if args.geofilter else None
    area, stats = build_navigable_area(
        chart,
        args.draught,
        args.clearance,
        geofilter=region,
        simplify_m=args.simplify,
        hazard_buffer_m=args.hazard_buffer,
        origin=tuple(args.origin) if args.origin else None,
    )
    summary = _summary(area, stats, read_s, chart.layer_counts(), args)
    if args.geojson:
        write_area_geojson(area, args.geojson)
        summary["outputs"]["geojson"] = str(args.geojson)
    if args.plot:
        from garrt_enc.chart_plot import plot_chart_stages  # matplotlib only when a plot is asked for

        plot_chart_stages(chart, area, region, args.plot)
        summary["outputs"]["plot"] = str(args.plot)
    json.dump(summary, sys.stdout)
    sys.stdout.write("\n")
    return 0


def _refuse_overwriting_inputs(out: Path | None, inputs: list[Path]) -> None:
    if out is None:
        return
    if out.exists() and any(p.exists() and out.resolve() == p.resolve() for p in inputs):
        raise InputError(f"refusing to overwrite the input file {out}")


def _summary(area: NavigableArea, stats, read_s: float, layer_counts: dict, args) -> dict:
    polygons = shapely.get_parts(area.geometry)
    east_min, north_min, east_max, north_max = shapely.bounds(area.geometry)
    bbox_area = float((east_max - east_min) * (north_max - north_min))  # the rejection sampler's box
    timings = {"read": read_s, **stats.timings_s}
    return {
        "sources": [str(p) for p in args.cells] + (["synthetic"] if args.synthetic else []),
        "layer_counts": layer_counts,
        "draught_m": args.draught,
        "clearance_m": args.clearance,
        "required_depth_m": args.draught + args.clearance,
        "geofilter": args.geofilter,
        "simplify_m": args.simplify,
        "hazard_buffer_m": args.hazard_buffer,
        "origin": {"lat": area.frame.origin_lat, "lon": area.frame.origin_lon},
        "area_m2": area.area_m2,
        "bbox_area_ratio": area.area_m2 / bbox_area if bbox_area > 0 else 0.0,
        "polygons": len(polygons),
        "holes": int(shapely.get_num_interior_rings(polygons).sum()),
        "vertices": stats.vertices_simplified,
        "vertices_unsimplified": stats.vertices_unsimplified,
        "vertex_reduction": stats.vertex_reduction,
        "depth_areas_used": stats.depth_areas_used,
        "obstacles_cut": stats.obstacles_cut,
        "triangles": len(area.triangles),
        "triangulation_vertices": len(area.vertices),
        "timings_s": timings,
        "configure_s": sum(stats.timings_s.values()),
        "outputs": {},
    }


def write_area_geojson(area: NavigableArea, path: Path) -> Path:
    """The navigable area as a GeoJSON FeatureCollection of one feature, WGS84 lon/lat."""
    geometry = area.frame.geometry_to_geodetic(area.geometry)
    feature = {
        "type": "Feature",
        "geometry": json.loads(shapely.to_geojson(geometry)),
        "properties": {
            "draught_m": area.draught_m,
            "clearance_m": area.clearance_m,
            "area_m2": area.area_m2,
            "origin_lat": area.frame.origin_lat,
            "origin_lon": area.frame.origin_lon,
            "source": area.source,
        },
    }
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [feature]}))
    return path
