"""Message fuzzing into the running nodes (hypothesis-generated): every subscription and service of
planner_node, density_node's get_density_grid and enc_map_node's parameters get garbage, then the
nodes must be alive and still answer correctly (a valid own ship + target still gives a plan).

GARRT_LONG_FUZZ=1 (`make fuzz`) multiplies the number of batches by 5."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from nav_msgs.msg import Path
from test_faults_planner import Traffic, load, start_nodes, success

from garrt_msgs.msg import (
    AisReport,
    DensityGrid,
    NavigableArea,
    VesselState,
    VesselStateArray,
    Waypoint,
    WaypointSequence,
)
from garrt_msgs.srv import GetDensityGrid, PlanPath
from ros_harness import LATCHED, set_parameters

pytestmark = pytest.mark.integration
LONG = os.environ.get("GARRT_LONG_FUZZ") == "1"
STATUSES = set(range(9))  # the WaypointSequence status constants


def fuzz(quick: int) -> settings:
    return settings(
        max_examples=quick * 5 if LONG else quick,
        deadline=None,
        suppress_health_check=list(HealthCheck),
        derandomize=not LONG,
        database=None,
    )


floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(-20000.0, 20000.0),
    st.sampled_from([0.0, -0.0, 1e-300, -1.0, 1e300, math.nan, math.inf, -math.inf]),
)
uint32 = st.integers(0, 2**32 - 1)
small_floats = st.lists(floats, max_size=12)


@st.composite
def stamps(draw):
    from builtin_interfaces.msg import Time

    return Time(sec=draw(st.integers(-(2**31), 2**31 - 1)), nanosec=draw(st.integers(0, 999_999_999)))


@st.composite
def vessel_states(draw) -> VesselState:
    msg = VesselState(mmsi=draw(uint32))
    for name in ("north", "east", "course", "speed", "heading", "length", "beam", "draught"):
        setattr(msg, name, draw(floats))
    if draw(st.booleans()):
        msg.header.stamp = draw(stamps())
    return msg


@st.composite
def ais_reports(draw) -> AisReport:
    msg = AisReport(mmsi=draw(uint32), ship_type=draw(st.integers(0, 65535)),
                    navigational_status=draw(st.integers(0, 255)))  # fmt: skip
    msg.latitude = draw(st.one_of(floats, st.floats(55.49, 55.51)))
    msg.longitude = draw(st.one_of(floats, st.floats(10.45, 10.55)))
    for name in ("sog", "cog", "heading", "draught", "length"):
        setattr(msg, name, draw(floats))
    msg.header.stamp = draw(stamps())
    return msg


@st.composite
def navigable_areas(draw) -> NavigableArea:
    msg = NavigableArea(origin_latitude=draw(floats), origin_longitude=draw(floats), draught=draw(floats))
    if draw(st.booleans()):  # consistent arrays: a small random polygon, sometimes self-crossing
        n = draw(st.integers(3, 8))
        msg.ring_east = draw(st.lists(floats, min_size=n, max_size=n))
        msg.ring_north = draw(st.lists(floats, min_size=n, max_size=n))
        msg.ring_lengths, msg.ring_is_hole = [n], [False]
        m = draw(st.integers(0, 6))
        msg.vertex_east = draw(st.lists(floats, min_size=m, max_size=m))
        msg.vertex_north = draw(st.lists(floats, min_size=m, max_size=m))
        msg.triangles = draw(
            st.lists(st.integers(0, max(m - 1, 0)), max_size=9).map(lambda t: t[: len(t) // 3 * 3])
        )
    else:  # anything, mismatched lengths included
        msg.ring_east, msg.ring_north = draw(small_floats), draw(small_floats)
        msg.ring_lengths = draw(st.lists(uint32, max_size=3))
        msg.ring_is_hole = draw(st.lists(st.booleans(), max_size=3))
        msg.vertex_east, msg.vertex_north = draw(small_floats), draw(small_floats)
        msg.triangles = draw(st.lists(uint32, max_size=7))
    return msg


@st.composite
def density_grids(draw) -> DensityGrid:
    rows, cols = draw(st.integers(0, 6)), draw(st.integers(0, 6))
    size = rows * cols if draw(st.booleans()) else draw(st.integers(0, 40))
    msg = DensityGrid(rows=draw(st.sampled_from([rows, 2**31])) if size == 0 else rows, cols=cols,
                      positions=draw(st.integers(0, 2**64 - 1)))  # fmt: skip
    msg.values = draw(
        st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), min_size=size, max_size=size)
    )
    for name in ("origin_latitude", "origin_longitude", "north0", "east0", "resolution",
                 "bandwidth_north", "bandwidth_east", "min_draught"):  # fmt: skip
        setattr(msg, name, draw(floats))
    return msg


@st.composite
def routes(draw) -> Path:
    poses = []
    for _ in range(draw(st.integers(0, 5))):
        pose = PoseStamped()
        pose.pose.position.x, pose.pose.position.y = draw(floats), draw(floats)
        poses.append(pose)
    return Path(poses=poses)


@st.composite
def plan_requests(draw) -> PlanPath.Request:
    return PlanPath.Request(
        own_ship=draw(vessel_states()),
        turning_radius=draw(floats),
        goal=Waypoint(north=draw(floats), east=draw(floats), acceptance_radius=draw(floats)),
        targets=draw(st.lists(vessel_states(), max_size=3)),
    )


def _assert_sane(plan: WaypointSequence) -> None:
    assert plan.status in STATUSES and plan.message
    points = [(w.east, w.north) for w in plan.waypoints]
    assert all(math.isfinite(v) for p in points for v in p), plan
    if plan.status == WaypointSequence.SUCCESS:
        assert len(points) >= 2 and math.isfinite(plan.cost) and plan.planning_time >= 0


def _route_message(area: NavigableArea, scenario) -> Path:
    """The scenario's own position -> goal as a nominal_route message."""
    from garrt_enc.local_frame import LocalFrame

    frame = LocalFrame(area.origin_latitude, area.origin_longitude)
    route = Path()
    for lat, lon in [(scenario.own_ship.lat, scenario.own_ship.lon), scenario.goal]:
        pose = PoseStamped()
        east, north = frame.to_local(lon, lat)
        pose.pose.position.x, pose.pose.position.y = float(east), float(north)
        route.poses.append(pose)
    return route


def test_planner_node_survives_message_fuzzing(launch, probe):
    scenario = load()
    _, planner = start_nodes(launch, scenario, time_budget_s=0.2, max_iterations=400, deadline_margin_s=1.0)
    area = probe.wait_for_message(NavigableArea, "navigable_area", timeout_s=60)
    traffic = Traffic(probe, scenario, area)
    traffic.until(success)
    node = probe.node
    publishers = {
        "own": node.create_publisher(VesselState, "own_ship/state", 10),
        "targets": node.create_publisher(VesselStateArray, "targets", 10),
        "ais": node.create_publisher(AisReport, "ais/reports", 100),
        "area": node.create_publisher(NavigableArea, "navigable_area", LATCHED),
        "grid": node.create_publisher(DensityGrid, "density_grid", LATCHED),
        "route": node.create_publisher(Path, "nominal_route", LATCHED),
    }
    for publisher in publishers.values():
        probe.wait_for_subscribers(publisher)
    messages = st.one_of(
        st.tuples(st.just("own"), vessel_states()),
        st.tuples(
            st.just("targets"),
            st.lists(vessel_states(), max_size=4).map(lambda v: VesselStateArray(vessels=v)),
        ),
        st.tuples(st.just("ais"), ais_reports()),
        st.tuples(st.just("area"), navigable_areas()),
        st.tuples(st.just("grid"), density_grids()),
        st.tuples(st.just("route"), routes()),
    )
    counts = {"messages": 0, "plan_path": 0}

    @fuzz(40)
    @given(batch=st.lists(messages, min_size=20, max_size=60), request=plan_requests())
    def send(batch, request):
        for kind, message in batch:
            publishers[kind].publish(message)
        counts["messages"] += len(batch)
        probe.executor.spin_once(timeout_sec=0.01)
        reply = probe.call(PlanPath, "plan_path", request, timeout_s=30)
        counts["plan_path"] += 1
        _assert_sane(reply.plan)
        assert planner.alive, planner.output()

    send()
    assert counts["messages"] >= 40 * 20, counts
    # Alive, and with the real chart and traffic back it plans the encounter again.
    assert planner.alive, planner.output()
    publishers["area"].publish(area)
    publishers["route"].publish(_route_message(area, scenario))  # a fuzzed route may have been taken
    # Fuzzed targets that looked real are tracks now: let them go stale; plan with the full budget.
    changed = set_parameters(
        probe, "planner_node", track_timeout_s=3.0, time_budget_s=1.0, max_iterations=20000
    )
    assert all(r.successful for r in changed)
    after = traffic.now_ns()
    mmsi = scenario.targets[0].mmsi  # the first plans may still see fuzzed tracks until they go stale

    def gives_way(p: WaypointSequence) -> bool:  # the target sailed on meanwhile: its class may change
        return success(p) and p.target_mmsi == mmsi

    try:
        plan = traffic.until(gives_way, after_ns=after)
    except TimeoutError:
        seen = [(p.status, p.message) for p in traffic.plans[-5:]]
        raise AssertionError(
            f"no plan after the fuzzing; last plans {seen}\n{planner.output()[-3000:]}"
        ) from None
    request = PlanPath.Request(own_ship=traffic.own, targets=traffic.targets, goal=Waypoint(
        east=plan.waypoints[-1].east, north=plan.waypoints[-1].north))  # fmt: skip
    assert probe.call(PlanPath, "plan_path", request, timeout_s=30).plan.status == WaypointSequence.SUCCESS
    print(f"planner_node fuzz: {counts}")


def test_density_node_survives_request_fuzzing(launch, probe, tmp_path):
    from garrt_planner.density.grid import DensityGrid as Grid

    grid_path = tmp_path / "grid.npz"
    values = np.exp(-(np.linspace(-2, 2, 40)[None, :] ** 2)) * np.ones((30, 1))
    Grid(55.5, 10.5, -750.0, -1000.0, 50.0, values, 100.0, 100.0, 5.0, 1234).save_npz(grid_path)
    density = launch("garrt_planner", "density_node", parameters={"grid_paths": [str(grid_path)]})
    counts = {"requests": 0}
    ready = GetDensityGrid.Request(min_draught=9.0)
    probe.spin_until(
        lambda: probe.call(GetDensityGrid, "get_density_grid", ready).success, 30, "the grid loaded"
    )

    @fuzz(150)
    @given(draught=floats)
    def ask(draught):
        reply = probe.call(GetDensityGrid, "get_density_grid", GetDensityGrid.Request(min_draught=draught))
        counts["requests"] += 1
        # the one class (vessels >= 5 m) serves every draught; above 5 m it stands in and says so
        fits = math.isfinite(draught) and draught >= 0.0
        assert reply.success == fits, (draught, reply.message)
        assert reply.message
        if fits:
            assert reply.grid.min_draught == 5.0 and reply.grid.rows == 30 and reply.grid.cols == 40
            assert reply.message.startswith("no density grid") == (draught > 5.0), reply.message

    ask()
    assert density.alive, density.output()
    reply = probe.call(GetDensityGrid, "get_density_grid", GetDensityGrid.Request(min_draught=9.0))
    assert reply.success and reply.grid.positions == 1234
    print(f"density_node fuzz: {counts}")


def test_enc_map_node_survives_parameter_fuzzing(launch, probe):
    scenario = load()
    from garrt_planner.bridge.suite_setup import enc_map_parameters
    from garrt_planner.planning.scenario import chart_paths

    chart = launch("garrt_enc", "enc_map_node", parameters=enc_map_parameters(scenario))
    first = probe.wait_for_message(NavigableArea, "navigable_area", timeout_s=60)
    names = ["draught_m", "clearance_m", "simplify_m", "hazard_buffer_m", "origin_lat", "origin_lon"]
    values = {
        **{name: floats for name in names},
        "geofilter": st.lists(st.one_of(floats, st.floats(10.3, 10.7), st.floats(55.4, 55.6)), max_size=5),
        "chart_paths": st.lists(st.one_of(st.text(max_size=20), st.just(str(chart_paths(scenario)[0]))), max_size=2),
        "synthetic": st.booleans(),
    }  # fmt: skip
    counts = {"set_parameters": 0}

    @fuzz(40)
    @given(
        changes=st.dictionaries(st.sampled_from(sorted(values)), st.none(), min_size=1, max_size=3),
        data=st.data(),
    )
    def change(changes, data):
        drawn = {name: data.draw(values[name]) for name in changes}
        results = set_parameters(probe, "enc_map_node", **drawn)
        counts["set_parameters"] += 1
        assert all(r.successful or r.reason for r in results)
        assert chart.alive, chart.output()

    change()
    # Back to the scenario's settings: the same area again, from a node that never went down.
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    settings = {k: v for k, v in enc_map_parameters(scenario).items() if k != "synthetic"}
    restore = [Parameter(k, value=v) for k, v in settings.items()]
    restore += [Parameter("chart_paths", value=[str(chart_paths(scenario)[0])]),  # the synthetic chart's file
                Parameter("synthetic", value=False), Parameter("hazard_buffer_m", value=20.0),
                Parameter("geofilter", Parameter.Type.DOUBLE_ARRAY, []),
                Parameter("origin_lat", value=first.origin_latitude),  # NaN ("the centre") is refused
                Parameter("origin_lon", value=first.origin_longitude)]  # fmt: skip
    request = SetParameters.Request(parameters=[p.to_parameter_msg() for p in restore])
    results = probe.call(SetParameters, "/enc_map_node/set_parameters", request).results
    assert all(r.successful for r in results), [r.reason for r in results]
    stamp = probe.node.get_clock().now().nanoseconds
    again = probe.wait_for_message(
        NavigableArea, "navigable_area", timeout_s=60,
        accept=lambda m: m.header.stamp.sec * 10**9 + m.header.stamp.nanosec > stamp,
    )  # fmt: skip
    assert again.area == pytest.approx(first.area, rel=1e-9)
    assert chart.alive, chart.output()
    print(f"enc_map_node fuzz: {counts}")
