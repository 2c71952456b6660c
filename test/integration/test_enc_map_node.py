"""enc_map_node as a real process: latched navigable area, run-time draught changes, bad input."""

from __future__ import annotations

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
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
