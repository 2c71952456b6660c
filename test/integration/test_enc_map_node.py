"""enc_map_node as a real process: latched navigable area, run-time draught and water level
changes, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from pyproj import Transformer
from std_msgs.msg import Float64
from visualization_msgs.msg import MarkerArray

from data_paths import shared_data
from garrt_msgs.msg import NavigableArea
from ros_harness import LATCHED, set_parameters

pytestmark = pytest.mark.integration
GEOFILTER = [-76.55, 38.30, -76.30, 38.65]


def _diagnostic(probe, accept) -> DiagnosticStatus:
    array = probe.wait_for_message(
        DiagnosticArray, "/diagnostics", qos=10, accept=lambda a: any(accept(s) for s in a.status)
    )
    return next(s for s in array.status if accept(s))


def test_late_subscriber_gets_the_area_and_a_new_draught_republishes(launch, probe):
    cell = shared_data("enc/US4MD81M/US4MD81M.000")
    node = launch(
        "garrt_enc",
        "enc_map_node",
        parameters={"chart_paths": [str(cell)], "draught_m": 5.0, "geofilter": GEOFILTER},
    )
    # Subscribe only once the area is out: transient-local QoS must still deliver it.
    _diagnostic(probe, lambda s: s.name.startswith("enc_map_node") and s.level == DiagnosticStatus.OK)
    shallow = probe.wait_for_message(NavigableArea, "navigable_area", qos=LATCHED)
    assert shallow.draught == 5.0 and shallow.area > 1e8
    assert len(shallow.triangles) % 3 == 0 and len(shallow.triangles) > 0
    markers = probe.wait_for_message(MarkerArray, "navigable_area/markers", qos=LATCHED)
    assert {m.ns for m in markers.markers} == {"navigable_area"}
    assert [m.text for m in markers.markers if m.text] == [shallow.under_keel]
    assert "survey CATZOC" in shallow.under_keel and shallow.clearance == 0.5  # the defaults of the core

    assert set_parameters(probe, "enc_map_node", draught_m=9.5)[0].successful
    deep = probe.wait_for_message(NavigableArea, "navigable_area", accept=lambda m: m.draught == 9.5)
    assert 0 < deep.area < shallow.area  # deeper draught, less water
    assert node.alive, node.output()


def test_bad_input_is_reported_and_the_node_stays_up(launch, probe, tmp_path):
    not_a_chart = tmp_path / "garbage.000"
    not_a_chart.write_bytes(b"\x00\x17 this is not an ISO 8211 file" * 50)
    node = launch("garrt_enc", "enc_map_node", parameters={"chart_paths": [str(tmp_path / "missing.000")]})
    error = _diagnostic(probe, lambda s: s.level == DiagnosticStatus.ERROR)
    assert "missing.000" in error.message

    assert set_parameters(probe, "enc_map_node", chart_paths=[str(not_a_chart)])[0].successful
    _diagnostic(probe, lambda s: s.level == DiagnosticStatus.ERROR and "garbage.000" in s.message)

    refused = set_parameters(probe, "enc_map_node", draught_m=float("nan"))[0]
    assert not refused.successful and "draught_m" in refused.reason

    cell = shared_data("enc/US4MD81M/US4MD81M.000")
    assert set_parameters(probe, "enc_map_node", chart_paths=[str(cell)], geofilter=[10.0, 55.0, 10.1, 55.1])[
        0
    ].successful
    _diagnostic(probe, lambda s: s.level == DiagnosticStatus.ERROR and "geofilter" in s.message.lower())

    assert set_parameters(probe, "enc_map_node", geofilter=GEOFILTER)[0].successful
    area = probe.wait_for_message(NavigableArea, "navigable_area")
    assert area.area > 0
    assert node.alive, node.output()


def _square_feature(lon, lat, side, depth_m):
    ring = [[lon, lat], [lon + side, lat], [lon + side, lat + side], [lon, lat + side], [lon, lat]]
    return {
        "type": "Feature",
        "properties": {"DRVAL1": depth_m},
        "geometry": {"type": "Polygon", "coordinates": [ring]},
    }


def test_a_bank_navigable_at_high_water_only_switches_with_the_water_level_topic(launch, probe, tmp_path):
    # a 20 m channel and a 6 m bank beside it; draught 6 m + the default clearance 0.5 m needs 6.5 m
    channel, bank = (10.0, 55.0, 0.01, 20.0), (10.01, 55.0, 0.01, 6.0)
    chart = tmp_path / "bank.geojson"
    features = [_square_feature(*channel), _square_feature(*bank)]
    chart.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    to_local = Transformer.from_crs(
        "EPSG:4326", "+proj=aeqd +lat_0=55.0 +lon_0=10.0 +datum=WGS84", always_xy=True
    )

    def area_m2(lon, lat, side, _):
        square = shapely.segmentize(shapely.box(lon, lat, lon + side, lat + side), 1e-4)
        return shapely.transform(
            square, lambda xy: np.column_stack(to_local.transform(xy[:, 0], xy[:, 1]))
        ).area

    low_m2, high_m2 = area_m2(*channel), area_m2(*channel) + area_m2(*bank)
    parameters = {"chart_paths": [str(chart)], "draught_m": 6.0, "simplify_m": 0.0, "origin_lat": 55.0,
                  "origin_lon": 10.0}  # fmt: skip
    node = launch("garrt_enc", "enc_map_node", parameters=parameters)
    areas = probe.collect(NavigableArea, "navigable_area", LATCHED)
    probe.spin_until(lambda: areas, 30.0, "the first navigable area")
    assert areas[-1].area == pytest.approx(low_m2, rel=1e-6) and "water level" not in areas[-1].under_keel

    level = probe.node.create_publisher(Float64, "water_level", 10)
    probe.wait_for_subscribers(level)
    level.publish(Float64(data=1.0))  # 6 + 1 >= 6.5: the bank is water now
    probe.spin_until(lambda: areas[-1].area == pytest.approx(high_m2, rel=1e-6), 15.0, "the high-water area")
    assert "+ water level 1 >=" in areas[-1].under_keel
    count = len(areas)
    level.publish(Float64(data=float("nan")))  # ignored, with a warning
    level.publish(Float64(data=1.05))  # within the 0.1 m threshold: no new area
    with pytest.raises(TimeoutError):
        probe.spin_until(lambda: len(areas) > count, 2.0, "an area that should not come")
    level.publish(Float64(data=-0.2))  # 6 - 0.2 < 6.5: the bank dries out of reach again
    probe.spin_until(lambda: areas[-1].area == pytest.approx(low_m2, rel=1e-6), 15.0, "the low-water area")
    assert "- water level 0.2 >=" in areas[-1].under_keel
    assert node.alive and "ignored a water level of nan" in node.output(), node.output()
    refused = set_parameters(probe, "enc_map_node", block_coefficient=1.5)[0]
    assert not refused.successful and "block_coefficient" in refused.reason
    assert set_parameters(probe, "enc_map_node", squat_water="canal")[0].successful
    _diagnostic(
        probe, lambda s: s.level == DiagnosticStatus.ERROR and "squat_water must be one of" in s.message
    )
    assert node.alive, node.output()
