"""enc_map_node as a real process: a managed node through every transition, a latched navigable
area, run-time draught changes, parameters refused with a reason, and bad charts failing configure."""

from __future__ import annotations

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from visualization_msgs.msg import MarkerArray

from data_paths import shared_data
from garrt_msgs.msg import NavigableArea
from ros_harness import LATCHED, change_state, lifecycle_state, set_parameters

pytestmark = pytest.mark.integration
GEOFILTER = [-76.55, 38.30, -76.30, 38.65]


def _diagnostic(probe, accept) -> DiagnosticStatus:
    array = probe.wait_for_message(
        DiagnosticArray, "/diagnostics", qos=10, accept=lambda a: any(accept(s) for s in a.status)
    )
    return next(s for s in array.status if accept(s))


def test_every_transition_and_a_late_subscriber_gets_the_area(launch, probe):
    cell = shared_data("enc/US4MD81M/US4MD81M.000")
    node = launch(
        "garrt_enc",
        "enc_map_node",
        parameters={
            "chart_paths": [str(cell)],
            "draught_m": 5.0,
            "geofilter": GEOFILTER,
            "frame_id": "chart",
        },
        activate=False,
    )
    assert lifecycle_state(probe, "enc_map_node") == "unconfigured"
    # Nothing is published before activation, configure or not.
    areas = probe.collect(NavigableArea, "navigable_area", LATCHED)
    assert change_state(probe, "enc_map_node", "configure")
    assert lifecycle_state(probe, "enc_map_node") == "inactive"
    probe.spin_until(lambda: probe.node.count_publishers("navigable_area") > 0, 15, "the area publisher")
    probe.executor.spin_once(timeout_sec=1.0)
    assert not areas, "an inactive node published"

    assert change_state(probe, "enc_map_node", "activate")
    _diagnostic(probe, lambda s: s.name.startswith("enc_map_node") and s.message.startswith("active:"))
    # Subscribe only once the area is out: transient-local QoS must still deliver it.
    shallow = probe.wait_for_message(NavigableArea, "navigable_area", qos=LATCHED)
    assert shallow.draught == 5.0 and shallow.area > 1e8 and shallow.header.frame_id == "chart"
    assert len(shallow.triangles) % 3 == 0 and len(shallow.triangles) > 0
    markers = probe.wait_for_message(MarkerArray, "navigable_area/markers", qos=LATCHED)
    assert {m.ns for m in markers.markers} == {"navigable_area"}
    assert {m.header.frame_id for m in markers.markers} == {"chart"}

    # A new draught at run time is built and published.
    assert set_parameters(probe, "enc_map_node", draught_m=9.5)[0].successful
    deep = probe.wait_for_message(NavigableArea, "navigable_area", accept=lambda m: m.draught == 9.5)
    assert 0 < deep.area < shallow.area  # deeper draught, less water

    # Deactivated: a change is built but not published.
    assert change_state(probe, "enc_map_node", "deactivate")
    assert lifecycle_state(probe, "enc_map_node") == "inactive"
    received = probe.collect(NavigableArea, "navigable_area", LATCHED)
    probe.spin_until(lambda: bool(received), 15, "the latched area")  # the last one, from history
    count = len(received)
    assert set_parameters(probe, "enc_map_node", draught_m=7.0)[0].successful
    _diagnostic(probe, lambda s: s.name.startswith("enc_map_node") and "draught 7 m" in s.message)
    probe.executor.spin_once(timeout_sec=0.5)
    assert len(received) == count and all(m.draught == 9.5 for m in received)
    assert change_state(probe, "enc_map_node", "activate")
    probe.wait_for_message(NavigableArea, "navigable_area", accept=lambda m: m.draught == 7.0)

    # Cleanup drops the publishers, shutdown finalizes; the node stays up until stopped.
    assert change_state(probe, "enc_map_node", "deactivate")
    assert change_state(probe, "enc_map_node", "cleanup")
    assert lifecycle_state(probe, "enc_map_node") == "unconfigured"
    probe.spin_until(lambda: probe.node.count_publishers("navigable_area") == 0, 15, "the publisher gone")
    assert change_state(probe, "enc_map_node", "shutdown")
    assert lifecycle_state(probe, "enc_map_node") == "finalized"
    assert node.alive, node.output()


def test_parameters_are_checked_by_type_range_length_and_read_only(launch, probe):
    launch("garrt_enc", "enc_map_node", parameters={"synthetic": True})
    refusals = {
        "draught_m": float("nan"),
        "clearance_m": -1.0,
        "simplify_m": 5000.0,
        "geofilter": [10.4, 55.4, 10.6],
        "origin_lat": 91.0,
        "frame_id": "odom",
    }
    for name, value in refusals.items():
        (result,) = set_parameters(probe, "enc_map_node", **{name: value})
        assert not result.successful and name in result.reason, (name, result.reason)
    (wrong_type,) = set_parameters(probe, "enc_map_node", draught_m="deep")
    assert not wrong_type.successful and "type" in wrong_type.reason.lower()
    (accepted,) = set_parameters(probe, "enc_map_node", geofilter=[10.40, 55.46, 10.60, 55.54])
    assert accepted.successful


def test_a_bad_chart_fails_configure_with_the_reason(launch, probe, tmp_path):
    not_a_chart = tmp_path / "garbage.000"
    not_a_chart.write_bytes(b"\x00\x17 this is not an ISO 8211 file" * 50)
    node = launch(
        "garrt_enc",
        "enc_map_node",
        parameters={"chart_paths": [str(tmp_path / "missing.000")]},
        activate=False,
    )
    assert not change_state(probe, "enc_map_node", "configure")
    error = _diagnostic(probe, lambda s: s.level == DiagnosticStatus.ERROR)
    assert error.message.startswith("configure failed") and "missing.000" in error.message
    assert lifecycle_state(probe, "enc_map_node") == "unconfigured"

    assert set_parameters(probe, "enc_map_node", chart_paths=[str(not_a_chart)])[0].successful
    assert not change_state(probe, "enc_map_node", "configure")
    _diagnostic(probe, lambda s: s.level == DiagnosticStatus.ERROR and "garbage.000" in s.message)

    cell = shared_data("enc/US4MD81M/US4MD81M.000")
    assert set_parameters(probe, "enc_map_node", chart_paths=[str(cell)], geofilter=[10.0, 55.0, 10.1, 55.1])[
        0
    ].successful
    assert not change_state(probe, "enc_map_node", "configure")
    _diagnostic(probe, lambda s: s.level == DiagnosticStatus.ERROR and "geofilter" in s.message.lower())

    # Good settings: it configures and activates, and a bad run-time change keeps the last good area.
    assert set_parameters(probe, "enc_map_node", geofilter=GEOFILTER)[0].successful
    assert change_state(probe, "enc_map_node", "configure") and change_state(
        probe, "enc_map_node", "activate"
    )
    area = probe.wait_for_message(NavigableArea, "navigable_area")
    assert area.area > 0
    assert set_parameters(probe, "enc_map_node", chart_paths=[str(not_a_chart)])[0].successful
    kept = _diagnostic(probe, lambda s: s.level == DiagnosticStatus.ERROR and "garbage.000" in s.message)
    assert kept.message.startswith("kept the last good content")
    assert lifecycle_state(probe, "enc_map_node") == "active"
    assert node.alive, node.output()
