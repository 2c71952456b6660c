"""traffic_node as a real process on simulated time: AIS at the class A intervals, the target picture."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import yaml
from builtin_interfaces.msg import Time
from rosgraph_msgs.msg import Clock

from garrt_enc.local_frame import LocalFrame
from garrt_msgs.msg import AisReport, VesselStateArray

pytestmark = pytest.mark.integration

ORIGIN = (55.5, 10.5)
START_S = 1_800_000_000.0  # POSIX time of scenario time 0
KNOT = 1852.0 / 3600.0
TARGETS = [  # 10 kn: a report every 10 s; 18 kn: every 6 s (ITU-R M.1371-5 Annex 1 Table 1)
    {"mmsi": 219000001, "lat": 55.51, "lon": 10.49, "course_deg": 90.0, "speed_kn": 10.0, "length_m": 120.0},
    {"mmsi": 219000002, "lat": 55.49, "lon": 10.52, "course_deg": 315.0, "speed_kn": 18.0, "length_m": 200.0},
]


def _drive_clock(probe, seconds: float, step_s: float = 0.5, period_s: float = 0.02) -> None:
    """Publish /clock from START_S for `seconds` of simulated time, step_s per period_s of wall time."""
    publisher = probe.node.create_publisher(Clock, "/clock", 10)
    probe.wait_for_subscribers(publisher)
    t = START_S
    while t <= START_S + seconds:
        ns = round(t * 1e9)
        publisher.publish(Clock(clock=Time(sec=ns // 10**9, nanosec=ns % 10**9)))
        wall = time.monotonic() + period_s
        while time.monotonic() < wall:
            probe.executor.spin_once(timeout_sec=0.005)
        t += step_s


def _stamp(msg) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


def _launch(launch, **parameters):
    return launch(
        "garrt_ais_sim",
        "traffic_node",
        parameters={
            "targets_yaml": yaml.safe_dump(TARGETS),
            "origin_lat": ORIGIN[0],
            "origin_lon": ORIGIN[1],
            "start_time_s": START_S,
            "use_sim_time": True,
            "update_period_s": 0.5,
            **parameters,
        },
    )


def test_reports_at_class_a_intervals_on_the_true_tracks(launch, probe):
    node = _launch(launch, seed=3)
    reports = probe.collect(AisReport, "ais/reports", 100)
    pictures = probe.collect(VesselStateArray, "targets", 100)
    _drive_clock(probe, seconds=300.0)
    expected = {t["mmsi"]: int(280 / interval) for t, interval in zip(TARGETS, (10.0, 6.0), strict=True)}

    def all_arrived() -> bool:  # each target's reports of the 300 s, not only enough of them in all
        return all(sum(r.mmsi == m for r in reports) >= n for m, n in expected.items())

    probe.spin_until(all_arrived, 20, "the AIS reports of 300 s")
    assert node.alive, node.output()

    frame = LocalFrame(*ORIGIN)
    for target, interval in zip(TARGETS, (10.0, 6.0), strict=True):
        mine = [r for r in reports if r.mmsi == target["mmsi"]]
        times = np.array([_stamp(r) for r in mine])
        assert np.allclose(np.diff(times), interval, atol=1e-6), np.diff(times)
        assert START_S <= times[0] < START_S + interval  # the first report at a random phase
        assert len(mine) >= int(280 / interval)
        # Positions on the constant-velocity track from the scenario start, in the map frame.
        east0, north0 = frame.to_local(target["lon"], target["lat"])
        course, speed = math.radians(target["course_deg"]), target["speed_kn"] * KNOT
        east, north = frame.to_local(
            np.array([r.longitude for r in mine]), np.array([r.latitude for r in mine])
        )
        dt = times - START_S
        assert np.allclose(east, east0 + speed * dt * math.sin(course), atol=0.5)
        assert np.allclose(north, north0 + speed * dt * math.cos(course), atol=0.5)
        assert all(math.isclose(r.sog, speed) and math.isclose(r.cog, course) for r in mine)
        assert all(r.length == target["length_m"] and math.isnan(r.draught) for r in mine)

    assert pictures and all(len(p.vessels) == 2 for p in pictures)
    last = pictures[-1]
    dt = _stamp(last) - START_S
    assert 250.0 < dt <= 301.0
    first = next(v for v in last.vessels if v.mmsi == TARGETS[0]["mmsi"])
    east0, north0 = frame.to_local(TARGETS[0]["lon"], TARGETS[0]["lat"])
    assert math.isclose(first.east, east0 + 10 * KNOT * dt, abs_tol=0.5)
    assert math.isclose(first.north, north0, abs_tol=0.5)


def test_dropouts_keep_the_schedule_and_noise_stays_near_the_track(launch, probe):
    node = _launch(launch, seed=5, dropout_probability=0.4, position_noise_m=15.0)
    reports = probe.collect(AisReport, "ais/reports", 100)
    _drive_clock(probe, seconds=300.0)
    probe.spin_until(lambda: len(reports) >= 30, 10, "AIS reports")
    assert node.alive, node.output()

    frame = LocalFrame(*ORIGIN)
    mine = [r for r in reports if r.mmsi == TARGETS[1]["mmsi"]]
    times = np.array([_stamp(r) for r in mine])
    gaps = np.diff(times) / 6.0
    assert np.allclose(gaps, np.round(gaps), atol=1e-6) and gaps.max() >= 2  # reports lost, schedule kept
    assert 0.3 * 50 < len(mine) < 0.9 * 50  # about 60 % of the 50 scheduled reports arrive
    east0, north0 = frame.to_local(TARGETS[1]["lon"], TARGETS[1]["lat"])
    course, speed = math.radians(TARGETS[1]["course_deg"]), TARGETS[1]["speed_kn"] * KNOT
    east, north = frame.to_local(np.array([r.longitude for r in mine]), np.array([r.latitude for r in mine]))
    dt = times - START_S
    error = np.hypot(
        east - (east0 + speed * dt * math.sin(course)), north - (north0 + speed * dt * math.cos(course))
    )
    assert 5.0 < np.sqrt(np.mean(error**2)) < 40.0  # 2-D rms of 15 m per axis is about 21 m
    assert error.max() < 5 * 15.0 * math.sqrt(2)
