"""The scenario YAML of `garrt plan`, `garrt sim` and `garrt verify` (docs/scenario-format.md).

Keys are checked strictly: an unknown or mistyped key is an InputError naming it and the closest
valid key. Degrees and knots are converted to radians and m/s here, at the edge. Relative paths are
relative to the scenario file; `chart: {synthetic: strait}` selects the embedded default chart.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml

from garrt_ais_sim.ais.records import NAV_STATUS_UNDEFINED
from garrt_ais_sim.traffic.scenario import NAV_STATUS_UNDER_WAY
from garrt_enc.area.navigable_area import NavigableArea
from garrt_enc.chart.under_keel import UnderKeelClearance, under_keel_defaults
from garrt_enc.errors import InputError
from garrt_enc.local_frame import LocalFrame
from garrt_enc.units import KNOT_M_S
from garrt_planner.density.params import default_sog_range_kn, density_defaults
from garrt_planner.encounter.kinematics import OwnShip, Vessel
from garrt_planner.planning.problem import PlannerParameters, PlanningProblem
from garrt_planner.planning.yaml_checks import POINT, check_keys, closest, point, section
from garrt_planner.search.search_types import SearchParameters

if TYPE_CHECKING:
    from garrt_enc.chart.reader import ChartData
    from garrt_planner.density.grid import DensityGrid

SYNTHETIC_CHARTS = ("strait",)

# section -> {key: (kind, required)}; kinds: number, int, str, bool, paths, box, range, point, points
_OWN_SHIP = {
    "lat": ("number", True),
    "lon": ("number", True),
    "course_deg": ("number", True),
    "speed_kn": ("number", True),
    "length_m": ("number", True),
    "draught_m": ("number", True),
    "turning_radius_m": ("number", True),
    "beam_m": ("number", False),  # default: length / LENGTH_BEAM_RATIO (encounter/kinematics.py)
    "yaw_time_constant_s": ("number", False),  # Nomoto T; default from the length and speed (kinematics.py)
}
_TARGET = {
    "mmsi": ("int", True),
    "lat": ("number", True),
    "lon": ("number", True),
    "course_deg": ("number", True),
    "speed_kn": ("number", True),
    "length_m": ("number", True),
    "route": ("points", False),  # the target sails through these {lat, lon} instead of holding course
    "nav_status": ("int", False),  # the ITU-R M.1371 navigational status it reports (default 0, under way)
}
_SCHEMA: dict[str, dict[str, tuple[str, bool]]] = {
    "chart": {
        "cells": ("paths", False),
        "synthetic": ("str", False),
        "clearance_m": ("number", False),
        "water_level_m": ("number", False),
        "block_coefficient": ("number", False),
        "squat_water": ("str", False),
        "survey_uncertainty": ("bool", False),
        "unassessed_survey": ("str", False),
        "geofilter": ("box", False),
        "simplify_m": ("number", False),
    },
    "density": {
        "ais": ("paths", False),
        "grid": ("path", False),
        "bandwidth_m": ("number", False),
        "resolution_m": ("number", False),
        "sog_kn": ("range", False),
    },
    "own_ship": _OWN_SHIP,
    "goal": POINT,
    "planner": {
        "w1": ("number", False),
        "w2": ("number", False),
        "time_budget_s": ("number", False),
        "max_iterations": ("int", False),
        "step_m": ("number", False),
        "seed": ("int", False),
        "cross_track_allowance_m": ("number", False),
    },
}
_TOP = {"name", "chart", "density", "own_ship", "goal", "nominal_route", "targets", "planner"}
_REQUIRED_TOP = ("chart", "own_ship", "goal")
_SEARCH, _PLANNER = SearchParameters(), PlannerParameters()
PLANNER_DEFAULTS = {  # from the core's dataclasses
    "w1": _PLANNER.w1,
    "w2": _PLANNER.w2,
    "time_budget_s": _SEARCH.time_budget_s,
    "max_iterations": _SEARCH.max_iterations,
    "step_m": _SEARCH.step_m,
    "seed": _SEARCH.seed,
    "cross_track_allowance_m": None,  # from the own ship (PlannerParameters)
}
# The chart section's under-keel terms (the squat speed is the own ship's speed), defaults from the core.
CHART_UNDER_KEEL_KEYS = (
    "clearance_m",
    "water_level_m",
    "block_coefficient",
    "squat_water",
    "survey_uncertainty",
    "unassessed_survey",
)
CHART_DEFAULTS = {**{key: under_keel_defaults()[key] for key in CHART_UNDER_KEEL_KEYS}, "simplify_m": 0.0}
DENSITY_PAD_BANDWIDTHS = 3.0  # the density grid reaches this far beyond the navigable area
DENSITY_DEFAULTS = {
    "bandwidth_m": density_defaults()["bandwidth_m"],
    "resolution_m": density_defaults()["resolution_m"],
    "sog_kn": default_sog_range_kn(),
}  # from DensityParams, the one source of the density defaults


@dataclass(frozen=True)
class GeoVessel:
    """A vessel as the scenario gives it: degrees and knots."""

    lat: float
    lon: float
    course_deg: float
    speed_kn: float
    length_m: float
    mmsi: int = 0
    draught_m: float = 0.0
    turning_radius_m: float = 0.0
    beam_m: float | None = None  # None: from the length
    yaw_time_constant_s: float | None = None  # None: from the length and speed
    route: tuple[tuple[float, float], ...] = ()  # (lat, lon) waypoints of a target, deg
    nav_status: int = NAV_STATUS_UNDER_WAY  # ITU-R M.1371 navigational status of a target

    def in_frame(self, frame: LocalFrame) -> tuple[float, float, float, float]:
        """(east, north, course rad, speed m/s) in a local frame."""
        east, north = frame.to_local(self.lon, self.lat)
        return float(east), float(north), math.radians(self.course_deg % 360.0), self.speed_kn * KNOT_M_S


@dataclass(frozen=True)
class Scenario:
    path: Path
    name: str
    chart: dict[str, Any]  # cells (list of Path) or synthetic, under-keel terms, geofilter, simplify_m
    density: dict[str, Any] | None  # ais (list of Path) or grid (Path), bandwidth_m, resolution_m, sog_kn
    own_ship: GeoVessel
    goal: tuple[float, float]  # (lat, lon)
    nominal_route: list[tuple[float, float]]  # (lat, lon)
    targets: list[GeoVessel]
    planner: dict[str, Any]


def _vessel(values: dict, where: str, file: Path, own: bool) -> GeoVessel:
    if not -90.0 <= values["lat"] <= 90.0 or not -180.0 <= values["lon"] <= 180.0:
        raise InputError(f"{file}: '{where}' position out of range: lat {values['lat']}, lon {values['lon']}")
    if values["length_m"] <= 0.0:
        raise InputError(f"{file}: '{where}.length_m' must be > 0, got {values['length_m']}")
    if values["speed_kn"] < 0.0 or (own and values["speed_kn"] == 0.0):
        raise InputError(
            f"{file}: '{where}.speed_kn' must be {'> 0' if own else '>= 0'}, got {values['speed_kn']}"
        )
    for key in ("draught_m", "turning_radius_m"):
        if values.get(key, 0.0) < 0.0:
            raise InputError(f"{file}: '{where}.{key}' must be >= 0, got {values[key]}")
    if values.get("yaw_time_constant_s", 0.0) < 0.0:
        raise InputError(
            f"{file}: '{where}.yaw_time_constant_s' must be >= 0, got {values['yaw_time_constant_s']}"
        )
    if values.get("beam_m", 1.0) <= 0.0:
        raise InputError(f"{file}: '{where}.beam_m' must be > 0, got {values['beam_m']}")
    if not 0 <= values.get("nav_status", 0) <= NAV_STATUS_UNDEFINED:
        raise InputError(
            f"{file}: '{where}.nav_status' must be a navigational status 0..15, got {values['nav_status']}"
        )
    return GeoVessel(**values)


def load_scenario(path: str | Path) -> Scenario:
    """Read and check a scenario file; InputError names the file and the key at fault."""
    file = Path(path)
    try:
        data = yaml.safe_load(file.read_text())
    except OSError as error:
        raise InputError(f"cannot read scenario {file}: {error.strerror or error}") from error
    except yaml.YAMLError as error:  # one line: where and what, without PyYAML's excerpt
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        raise InputError(f"{file}: not valid YAML{where}: {problem}") from error
    check_keys(data, _TOP, _REQUIRED_TOP, "scenario", file)
    chart = {**CHART_DEFAULTS, **section(data["chart"], _SCHEMA["chart"], "chart", file)}
    if ("cells" in chart) == ("synthetic" in chart):
        raise InputError(f"{file}: 'chart' needs exactly one of 'cells' or 'synthetic'")
    if chart.get("synthetic") not in (None, *SYNTHETIC_CHARTS):
        raise InputError(
            f"{file}: unknown 'chart.synthetic' {chart['synthetic']!r}{closest(chart['synthetic'], SYNTHETIC_CHARTS)}"
        )
    density = None
    if data.get("density") is not None:
        density = {**DENSITY_DEFAULTS, **section(data["density"], _SCHEMA["density"], "density", file)}
        if ("ais" in density) == ("grid" in density):
            raise InputError(f"{file}: 'density' needs exactly one of 'ais' or 'grid'")
    own = _vessel(section(data["own_ship"], _OWN_SHIP, "own_ship", file), "own_ship", file, own=True)
    targets_raw = data.get("targets") or []
    if not isinstance(targets_raw, list):
        raise InputError(f"{file}: 'targets' must be a list, got {type(targets_raw).__name__}")
    targets = [
        _vessel(section(t, _TARGET, f"targets[{i}]", file), f"targets[{i}]", file, own=False)
        for i, t in enumerate(targets_raw)
    ]
    route_raw = data.get("nominal_route") or []
    if not isinstance(route_raw, list):
        raise InputError(f"{file}: 'nominal_route' must be a list of {{lat, lon}}")
    planner = {**PLANNER_DEFAULTS, **section(data.get("planner") or {}, _SCHEMA["planner"], "planner", file)}
    _check_planner(planner, file)
    name = data.get("name", file.stem)
    if not isinstance(name, str):
        raise InputError(f"{file}: 'name' must be a string, got {name!r}")
    try:
        _under_keel(chart, own)
    except InputError as error:
        raise InputError(f"{file}: 'chart': {error}") from error
    return Scenario(
        path=file,
        name=name,
        chart=chart,
        density=density,
        own_ship=own,
        goal=point(data["goal"], "goal", file),
        nominal_route=[point(p, f"nominal_route[{i}]", file) for i, p in enumerate(route_raw)],
        targets=targets,
        planner=planner,
    )


def _check_planner(planner: dict, file: Path) -> None:
    for key in ("time_budget_s", "step_m"):
        if planner[key] <= 0.0:
            raise InputError(f"{file}: 'planner.{key}' must be > 0, got {planner[key]}")
    if planner["cross_track_allowance_m"] is not None and planner["cross_track_allowance_m"] < 0.0:
        raise InputError(
            f"{file}: 'planner.cross_track_allowance_m' must be >= 0, got {planner['cross_track_allowance_m']}"
        )
    if planner["max_iterations"] < 1:
        raise InputError(f"{file}: 'planner.max_iterations' must be >= 1, got {planner['max_iterations']}")
    for key in ("w1", "w2"):
        if planner[key] < 0.0:
            raise InputError(f"{file}: 'planner.{key}' must be >= 0, got {planner[key]}")
    if planner["w1"] == 0.0 and planner["w2"] == 0.0:
        raise InputError(f"{file}: 'planner.w1' and 'planner.w2' are both 0")


def under_keel(scenario: Scenario) -> UnderKeelClearance:
    """The under-keel terms: the own ship's draught and speed (for squat), the chart section's rest."""
    return _under_keel(scenario.chart, scenario.own_ship)


def _under_keel(chart: dict[str, Any], own: GeoVessel) -> UnderKeelClearance:
    terms = {key: chart[key] for key in CHART_UNDER_KEEL_KEYS}
    return UnderKeelClearance(draught_m=own.draught_m, speed_m_s=own.speed_kn * KNOT_M_S, **terms)


def chart_paths(scenario: Scenario) -> list[Path]:
    """The chart files of a scenario (the embedded synthetic chart is written to the cache)."""
    if scenario.chart.get("synthetic"):
        from garrt_enc.chart.synthetic import default_chart_path

        return [default_chart_path()]
    return list(scenario.chart["cells"])


def load_chart(scenario: Scenario) -> ChartData:
    """The scenario's chart layers."""
    from garrt_enc.chart.reader import read_charts

    return read_charts(chart_paths(scenario))


def load_area(
    scenario: Scenario,
    simplify: bool = True,
    origin: LocalFrame | None = None,
    chart: ChartData | None = None,
) -> NavigableArea:
    """The navigable area for the own ship's under-keel terms (simplified unless told not to);
    `chart`: the scenario's chart when already read."""
    from garrt_enc.area.builder import build_navigable_area

    chart = chart if chart is not None else load_chart(scenario)
    area, _ = build_navigable_area(
        chart,
        under_keel(scenario),
        scenario.chart.get("geofilter"),
        scenario.chart["simplify_m"] if simplify else 0.0,
        origin=origin,
    )
    return area


def load_density(scenario: Scenario, area: NavigableArea) -> DensityGrid | None:
    """The density grid in the chart's frame over the navigable area, or None without a density section."""
    if scenario.density is None:
        return None
    from garrt_planner.density.experience import experience_class
    from garrt_planner.density.grid import DensityGrid
    from garrt_planner.density.params import DensityParams
    from garrt_planner.density.stream import build_density_grid_from_files

    spec, frame = scenario.density, area.frame
    if "grid" in spec:
        grid = DensityGrid.load_npz(spec["grid"])
        if not np.allclose(
            [grid.origin_lat, grid.origin_lon], [frame.origin_lat, frame.origin_lon], atol=1e-9
        ):
            raise InputError(
                f"{spec['grid']}: density grid origin ({grid.origin_lat}, {grid.origin_lon}) differs from the "
                f"chart frame ({frame.origin_lat}, {frame.origin_lon})"
            )
        experience = experience_class([grid.min_draught_m], scenario.own_ship.draught_m)
        if not experience.deep_enough:  # the experience must be of vessels at least as deep
            raise InputError(
                f"{spec['grid']}: {experience.describe()}; make the grid with "
                f"`garrt density ... --min-draught {scenario.own_ship.draught_m:g}`"
            )
        return grid
    pad = DENSITY_PAD_BANDWIDTHS * spec["bandwidth_m"]
    east_min, north_min, east_max, north_max = area.geometry.bounds
    bounds = (east_min - pad, north_min - pad, east_max + pad, north_max + pad)
    lon, lat = frame.to_geodetic(np.array(bounds[0::2]), np.array(bounds[1::2]))
    params = DensityParams(
        bbox_deg=(float(lon.min()), float(lat.min()), float(lon.max()), float(lat.max())),
        grid_bounds_m=bounds,
        sog_min_m_s=spec["sog_kn"][0] * KNOT_M_S,
        sog_max_m_s=spec["sog_kn"][1] * KNOT_M_S,
        min_draught_m=scenario.own_ship.draught_m,
        bandwidth_m=spec["bandwidth_m"],
        resolution_m=spec["resolution_m"],
        origin_deg=(frame.origin_lat, frame.origin_lon),
    )
    grid, _ = build_density_grid_from_files(spec["ais"], params)
    return grid


def density_origin(scenario: Scenario) -> LocalFrame | None:
    """A grid file fixes the frame: the chart is then built around the grid's origin."""
    if scenario.density is None or "grid" not in scenario.density:
        return None
    from garrt_planner.density.grid import DensityGrid

    grid = DensityGrid.load_npz(scenario.density["grid"])
    return LocalFrame(grid.origin_lat, grid.origin_lon)


def build_problem(
    scenario: Scenario, area: NavigableArea, density: DensityGrid | None = None
) -> PlanningProblem:
    frame = area.frame
    own = scenario.own_ship
    east, north, course, speed = own.in_frame(frame)
    own_ship = OwnShip(east, north, course, speed, own.length_m, 0, own.draught_m, own.turning_radius_m, own.beam_m,
                       own.yaw_time_constant_s)  # fmt: skip
    targets = [
        Vessel(*t.in_frame(frame), t.length_m, t.mmsi, nav_status=t.nav_status) for t in scenario.targets
    ]
    goal = frame.to_local(scenario.goal[1], scenario.goal[0])
    route = [tuple(map(float, frame.to_local(lon, lat))) for lat, lon in scenario.nominal_route]
    return PlanningProblem(
        area,
        own_ship,
        (float(goal[0]), float(goal[1])),
        targets,
        density,
        route or None,
        plan_without_risk=False,
    )


def planner_parameters(scenario: Scenario, **overrides: Any) -> PlannerParameters:
    """The scenario's planner section with command-line overrides (None values are ignored)."""
    values = {**scenario.planner, **{k: v for k, v in overrides.items() if v is not None}}
    search = SearchParameters(
        step_m=float(values["step_m"]),
        time_budget_s=float(values["time_budget_s"]),
        max_iterations=int(values["max_iterations"]),
        seed=int(values["seed"]),
    )
    return PlannerParameters(w1=float(values["w1"]), w2=float(values["w2"]), search=search,
                             cross_track_allowance_m=values["cross_track_allowance_m"])  # fmt: skip
