"""density_node as a real process: grids from real AIS, the GetDensityGrid service, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import OccupancyGrid

from data_paths import shared_data
from garrt_msgs.msg import DensityGrid
from garrt_msgs.srv import GetDensityGrid
from ros_harness import LATCHED, set_parameters

pytestmark = pytest.mark.integration
# Kattegat off Gothenburg: the drifting 9.4 m vessel plus the traffic of the 5-minute DMA sample.
KATTEGAT = [11.0, 57.45, 11.7, 58.1]


def _status(probe, accept) -> DiagnosticStatus:
    array = probe.wait_for_message(
        DiagnosticArray,
        "/diagnostics",
        qos=10,
        timeout_s=60,
        accept=lambda a: any(accept(s) for s in a.status),
    )
    return next(s for s in array.status if accept(s))


def test_grids_reach_a_late_subscriber_and_the_service_picks_the_class(launch, probe, tmp_path):
    ais = [
        shared_data("ais/dma_ais-sample_20131112_1200-1205.nmea.gz"),
        shared_data("ais/dma_538004030_drift_1.nmea"),
    ]
    node = launch(
        "garrt_planner",
        "density_node",
        parameters={
            "ais_paths": [str(path) for path in ais],
            "bbox": KATTEGAT,
            "draught_classes": [0.0, 5.0],
            "bandwidth_m": 300.0,
            "resolution_m": 100.0,
            "cache_dir": str(tmp_path / "cache"),
        },
    )
    _status(probe, lambda s: s.name.startswith("density_node") and s.level == DiagnosticStatus.OK)

    received = probe.collect(
        DensityGrid,
        "density_grid",
        LATCHED.__class__(depth=16, reliability=LATCHED.reliability, durability=LATCHED.durability),
    )
    probe.spin_until(lambda: len(received) >= 2, 15, "both latched grids")
    by_class = {g.min_draught: g for g in received}
    assert set(by_class) == {0.0, 5.0}
    assert by_class[0.0].positions > by_class[5.0].positions > 0
    values = np.asarray(by_class[0.0].values)
    assert values.size == by_class[0.0].rows * by_class[0.0].cols and math.isclose(values.max(), 1.0)

    reply = probe.call(GetDensityGrid, "get_density_grid", GetDensityGrid.Request(min_draught=7.5))
    assert reply.success and reply.grid.min_draught == 5.0
    shallow = probe.call(GetDensityGrid, "get_density_grid", GetDensityGrid.Request(min_draught=2.0))
    assert shallow.success and shallow.grid.min_draught == 0.0
    bad = probe.call(GetDensityGrid, "get_density_grid", GetDensityGrid.Request(min_draught=math.nan))
    assert not bad.success and "finite" in bad.message

    picture = probe.wait_for_message(OccupancyGrid, "density_grid/occupancy")
    assert max(picture.data) == 100 and picture.info.width == by_class[5.0].cols
    assert node.alive, node.output()


def test_bad_input_is_reported_and_the_node_stays_up(launch, probe, tmp_path):
    node = launch(
        "garrt_planner",
        "density_node",
        parameters={
            "ais_paths": [str(tmp_path / "missing.nmea")],
            "bbox": KATTEGAT,
            "cache_dir": str(tmp_path / "cache"),
        },
    )
    error = _status(probe, lambda s: s.level == DiagnosticStatus.ERROR)
    assert "missing.nmea" in error.message
    reply = probe.call(GetDensityGrid, "get_density_grid", GetDensityGrid.Request(min_draught=5.0))
    assert not reply.success and "no density grid" in reply.message

    garbage = tmp_path / "garbage.nmea"
    garbage.write_text("!AIVDM,1,1,,A,garbage*00\nnot ais at all\n")
    assert set_parameters(probe, "density_node", ais_paths=[str(garbage)])[0].successful
    _status(probe, lambda s: s.level == DiagnosticStatus.ERROR and "no AIS positions" in s.message)
    assert node.alive, node.output()
