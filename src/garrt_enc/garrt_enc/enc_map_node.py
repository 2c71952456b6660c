"""enc_map_node: a managed node publishing the navigable area for the configured charts and draught.

Lifecycle (garrt_enc.ros_lifecycle): configure checks the parameters, reads the charts and builds the
area (a missing or corrupt chart, a geofilter off the chart or no water deep enough fails configure
with the reason on /diagnostics); activate publishes it on `navigable_area` with transient-local QoS,
so a late subscriber still gets it (as Nav2's map_server does), with RViz markers on
`navigable_area/markers`. Setting the draught, clearance, geofilter, simplification, origin or charts
at run time rebuilds and republishes; a rebuild that fails keeps the last good area. `frame_id` is
read-only.
"""

from __future__ import annotations

import math
import sys
import time

from rclpy.parameter import Parameter
from visualization_msgs.msg import MarkerArray

from garrt_enc.area_builder import build_navigable_area
from garrt_enc.area_markers import area_markers
from garrt_enc.area_message import to_message
from garrt_enc.chart_reader import read_charts
from garrt_enc.local_frame import MAP_FRAME_ID
from garrt_enc.navigable_area import DEFAULT_CLEARANCE_M, DEFAULT_DRAUGHT_M
from garrt_enc.ros_lifecycle import ManagedNode
from garrt_enc.ros_parameters import ParameterSpec
from garrt_enc.ros_qos import LATCHED
from garrt_enc.ros_runtime import run_node
from garrt_msgs.msg import NavigableArea as NavigableAreaMsg

PARAMETERS = [
    ParameterSpec(
        "chart_paths",
        [],
        "S-57 cells (.000, updates beside them applied) or GeoPackage/GeoJSON depth areas",
        array_type=Parameter.Type.STRING_ARRAY,
    ),
    ParameterSpec("synthetic", False, "use the embedded synthetic strait instead of chart_paths"),
    ParameterSpec("draught_m", DEFAULT_DRAUGHT_M, "own ship's draught, m", minimum=0.0, maximum=30.0),
    ParameterSpec(
        "clearance_m",
        DEFAULT_CLEARANCE_M,
        "under-keel clearance, m: navigable where DRVAL1 >= draught + clearance",
        minimum=0.0,
        maximum=30.0,
    ),
    ParameterSpec(
        "geofilter",
        [],
        "crop box [lon_min, lat_min, lon_max, lat_max] in degrees; empty: whole chart",
        minimum=-180.0,
        maximum=180.0,
        array_type=Parameter.Type.DOUBLE_ARRAY,
        sizes=(0, 4),
    ),
    ParameterSpec(
        "simplify_m", 10.0, "simplification tolerance, m (never adds water)", minimum=0.0, maximum=1000.0
    ),
    ParameterSpec(
        "hazard_buffer_m",
        20.0,
        "clearance kept around wrecks, rocks and obstructions, m",
        minimum=0.0,
        maximum=5000.0,
    ),
    ParameterSpec(
        "origin_lat",
        math.nan,
        "latitude of the map-frame origin, deg; NaN: centre of the area",
        minimum=-90.0,
        maximum=90.0,
    ),
    ParameterSpec(
        "origin_lon",
        math.nan,
        "longitude of the map-frame origin, deg; NaN: centre of the area",
        minimum=-180.0,
        maximum=180.0,
    ),
    ParameterSpec("frame_id", MAP_FRAME_ID, "frame_id of the area and its markers", read_only=True),
]


class EncMapNode(ManagedNode):
    PARAMETERS = PARAMETERS

    def __init__(self) -> None:
        super().__init__("enc_map_node", "enc_map_node: navigable area")
        self._chart_key: tuple[str, ...] | None = None
        self._chart = None
        self._area = None

    def create_interfaces(self) -> None:
        self._area_publisher = self.create_lifecycle_publisher(NavigableAreaMsg, "navigable_area", LATCHED)
        self._marker_publisher = self.create_lifecycle_publisher(
            MarkerArray, "navigable_area/markers", LATCHED
        )

    def destroy_interfaces(self) -> None:
        self.destroy_lifecycle_publisher(self._area_publisher)
        self.destroy_lifecycle_publisher(self._marker_publisher)

    def free(self) -> None:
        self._chart = self._chart_key = self._area = None

    def load(self, values: dict) -> tuple[str, dict[str, object]]:
        start = time.monotonic()
        paths = self._chart_paths(values)
        if tuple(paths) != self._chart_key:  # reading is the slow part: only when the charts change
            self._chart, self._chart_key = read_charts(paths), tuple(paths)
        origin = None
        if math.isfinite(values["origin_lat"]) and math.isfinite(values["origin_lon"]):
            origin = (values["origin_lat"], values["origin_lon"])
        area, stats = build_navigable_area(
            self._chart,
            draught_m=values["draught_m"],
            clearance_m=values["clearance_m"],
            geofilter=tuple(values["geofilter"]) or None,
            simplify_m=values["simplify_m"],
            hazard_buffer_m=values["hazard_buffer_m"],
            origin=origin,
        )
        self._area = area
        message = (
            f"navigable area for draught {area.draught_m:g} m + clearance {area.clearance_m:g} m: "
            f"{area.area_m2 / 1e6:.2f} km2, {len(area.triangles)} triangles"
        )
        details = {
            "seconds": f"{time.monotonic() - start:.3f}",
            "origin": f"{area.frame.origin_lat:.6f}, {area.frame.origin_lon:.6f}",
            **{f"{stage}_s": f"{t:.3f}" for stage, t in stats.timings_s.items()},
        }
        return message, details

    def publish(self) -> None:
        stamp = self.get_clock().now().to_msg()
        frame_id = self.values()["frame_id"]
        self._area_publisher.publish(to_message(self._area, stamp, frame_id))
        self._marker_publisher.publish(area_markers(self._area, stamp, frame_id))

    @staticmethod
    def _chart_paths(values: dict) -> list[str]:
        if values["synthetic"]:
            from garrt_enc.synthetic_chart import default_chart_path

            return [str(default_chart_path())]
        if not values["chart_paths"]:
            raise ValueError("no chart: set chart_paths or synthetic:=true")
        return list(values["chart_paths"])


def main(args: list[str] | None = None) -> int:
    return run_node(EncMapNode, args=args)


if __name__ == "__main__":
    sys.exit(main())
