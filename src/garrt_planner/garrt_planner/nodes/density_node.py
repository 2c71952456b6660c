"""density_node: builds (or loads) the density grids for the configured draught classes and serves them.

Each class D is the kernel density of the AIS positions of vessels at least D deep (the paper's N_D).
Grids are published on `density_grid` with transient-local QoS (one message per class, all kept for
late subscribers), served by `get_density_grid` (GetDensityGrid: the largest class <= the asked
draught), and drawn as a nav_msgs/OccupancyGrid on `density_grid/occupancy`. Built grids are cached
on disk and reused while the AIS files and parameters are unchanged. Bad input goes to /diagnostics;
the node stays up.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from nav_msgs.msg import OccupancyGrid
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from garrt_ais_sim.ais_records import KNOT_M_S
from garrt_enc.ros_parameters import ParameterSpec, declare_parameters, parameter_values
from garrt_enc.ros_runtime import run_node
from garrt_enc.ros_status import NodeStatus
from garrt_msgs.msg import DensityGrid as DensityGridMsg
from garrt_msgs.srv import GetDensityGrid
from garrt_planner.density.grid import DensityGrid
from garrt_planner.density.params import DensityParams, default_sog_range_kn, density_defaults
from garrt_planner.density.stream import cached_density_grid
from garrt_planner.nodes.density_message import to_message, to_occupancy_grid

MAX_CLASSES = 16
DEFAULTS = density_defaults()
SOG_MIN_KN, SOG_MAX_KN = default_sog_range_kn()

PARAMETERS = [
    ParameterSpec(
        "ais_paths",
        [],
        "historical AIS files (NMEA, DMA/MarineCadastre CSV, Parquet, rosbag2)",
        array_type=Parameter.Type.STRING_ARRAY,
    ),
    ParameterSpec(
        "grid_paths",
        [],
        "ready grids (.npz from `garrt density`), used instead of ais_paths",
        array_type=Parameter.Type.STRING_ARRAY,
    ),
    ParameterSpec(
        "bbox",
        [],
        "region R [lon_min, lat_min, lon_max, lat_max], deg",
        array_type=Parameter.Type.DOUBLE_ARRAY,
    ),
    ParameterSpec("origin_lat", math.nan, "map-frame origin latitude, deg (the chart's); NaN: bbox centre"),
    ParameterSpec("origin_lon", math.nan, "map-frame origin longitude, deg (the chart's); NaN: bbox centre"),
    ParameterSpec(
        "draught_classes",
        [0.0],
        "minimum draughts D, m, one grid each",
        array_type=Parameter.Type.DOUBLE_ARRAY,
    ),
    ParameterSpec(
        "bandwidth_m", DEFAULTS["bandwidth_m"], "Gaussian kernel bandwidth h, m", minimum=1.0, maximum=10000.0
    ),
    ParameterSpec("resolution_m", DEFAULTS["resolution_m"], "grid cell size, m", minimum=1.0, maximum=5000.0),
    ParameterSpec("sog_min_kn", SOG_MIN_KN, "speed range V: lower bound, kn (paper: 0.5)", minimum=0.0),
    ParameterSpec("sog_max_kn", SOG_MAX_KN, "speed range V: upper bound, kn (paper: 50)", minimum=0.0),
    ParameterSpec(
        "cache_dir", str(Path.home() / ".cache" / "garrt" / "density"), "where built grids are kept"
    ),
    ParameterSpec(
        "visualised_draught", math.inf, "draught class drawn on density_grid/occupancy (inf: largest)"
    ),
]


class DensityNode(Node):
    def __init__(self) -> None:
        super().__init__("density_node")
        declare_parameters(self, PARAMETERS)
        latched = QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=MAX_CLASSES,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL,
        )
        self._grid_publisher = self.create_publisher(DensityGridMsg, "density_grid", latched)
        picture_qos = QoSProfile(
            depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
        )
        self._picture_publisher = self.create_publisher(OccupancyGrid, "density_grid/occupancy", picture_qos)
        self._status = NodeStatus(self, "density_node: density grids")
        self._grids: dict[float, DensityGrid] = {}
        self.create_service(GetDensityGrid, "get_density_grid", self._on_get_density_grid)
        self._build_requested = True
        self.add_post_set_parameters_callback(self._on_parameters_set)
        self.create_timer(0.1, self._build_if_requested, callback_group=MutuallyExclusiveCallbackGroup())

    def _on_parameters_set(self, params: list[Parameter]) -> None:
        self._build_requested = True

    def _on_get_density_grid(self, request, response):
        if not math.isfinite(request.min_draught) or request.min_draught < 0:
            response.success, response.message = (
                False,
                f"min_draught must be finite and >= 0, got {request.min_draught}",
            )
            return response
        grids = dict(self._grids)  # the build timer may replace the dict meanwhile
        fitting = [d for d in grids if d <= request.min_draught]
        if not fitting:
            response.success = False
            response.message = (
                f"no grid for draught {request.min_draught:g} m: classes {sorted(grids)}"
                if grids
                else f"no density grid yet ({self._status.message})"
            )
            return response
        best = max(fitting)
        response.success, response.grid = True, to_message(grids[best], self.get_clock().now().to_msg())
        response.message = f"grid of vessels >= {best:g} m deep, {grids[best].positions} positions"
        return response

    def _build_if_requested(self) -> None:
        if not self._build_requested:
            return
        self._build_requested = False
        try:
            grids, failures = self._build(parameter_values(self, PARAMETERS))
        except (ValueError, OSError) as error:  # InputError is a ValueError
            self._status.error(f"no density grid: {error}")
            return
        if not grids:
            self._status.error(f"no density grid: {'; '.join(failures)}")
            return
        self._grids = grids
        stamp = self.get_clock().now().to_msg()
        for grid in grids.values():
            self._grid_publisher.publish(to_message(grid, stamp))
        shown = self._get_parameter("visualised_draught")
        classes = [d for d in grids if d <= shown] or list(grids)
        self._picture_publisher.publish(to_occupancy_grid(grids[max(classes)], stamp))
        report = self._status.warn if failures else self._status.ok
        report(
            f"{len(grids)} density grid(s) for draught classes {sorted(grids)} m"
            + (f"; failed: {'; '.join(failures)}" if failures else ""),
            **{f"positions_{d:g}m": g.positions for d, g in grids.items()},
        )

    def _get_parameter(self, name: str):
        return parameter_values(self, [s for s in PARAMETERS if s.name == name])[name]

    def _build(self, values: dict) -> tuple[dict[float, DensityGrid], list[str]]:
        """The grids by draught class, and a message for each class that could not be built."""
        if values["grid_paths"]:
            loaded = [DensityGrid.load_npz(path) for path in values["grid_paths"]]
            return {grid.min_draught_m: grid for grid in loaded}, []
        if not values["ais_paths"]:
            raise ValueError("set ais_paths (historical AIS) or grid_paths (ready grids)")
        if len(values["bbox"]) != 4:
            raise ValueError(f"bbox needs [lon_min, lat_min, lon_max, lat_max], got {list(values['bbox'])}")
        classes = sorted(set(values["draught_classes"]))
        if not classes or len(classes) > MAX_CLASSES:
            raise ValueError(f"draught_classes needs 1 to {MAX_CLASSES} values, got {classes}")
        origin = None
        if math.isfinite(values["origin_lat"]) and math.isfinite(values["origin_lon"]):
            origin = (values["origin_lat"], values["origin_lon"])
        grids, failures = {}, []
        for draught in classes:
            params = DensityParams(
                bbox_deg=tuple(values["bbox"]),
                sog_min_m_s=values["sog_min_kn"] * KNOT_M_S,
                sog_max_m_s=values["sog_max_kn"] * KNOT_M_S,
                min_draught_m=draught,
                bandwidth_m=values["bandwidth_m"],
                resolution_m=values["resolution_m"],
                origin_deg=origin,
            )
            try:
                grids[draught], reused = cached_density_grid(values["cache_dir"], values["ais_paths"], params)
            except ValueError as error:  # e.g. no vessel that deep in the region
                failures.append(f"class {draught:g} m: {error}")
                continue
            self.get_logger().info(
                f"draught class {draught:g} m: {'cached' if reused else 'built'}, "
                f"{grids[draught].positions} positions"
            )
        return grids, failures


def main(args: list[str] | None = None) -> int:
    return run_node(DensityNode, args=args)


if __name__ == "__main__":
    sys.exit(main())
