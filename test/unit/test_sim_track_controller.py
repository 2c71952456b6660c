"""LOS track controller: zig-zag following, waypoint switching, replanning."""

from __future__ import annotations

import math

import pytest

from garrt_ais_sim.track_controller import LosController, Waypoint, as_waypoints
from garrt_ais_sim.vessel_model import ManoeuvringParameters, OwnShipModel, ShipState

SPEED = 6.0
DT = 1.0


def _sail(model: OwnShipModel, controller: LosController, max_steps: int = 5000) -> list:
    """Steer until the route is finished; returns (progress, state before the update) per step."""
    log = []
    for _ in range(max_steps):
        progress = controller.update(model.state.north, model.state.east)
        log.append((progress, model.state))
        if progress.finished:
            break
        model.step(DT, progress.desired_course)
    return log


ZIGZAG = [(0.0, 0.0, 100.0), (2000.0, 1000.0, 100.0), (4000.0, -1000.0, 100.0), (6000.0, 1000.0, 100.0)]


def test_zigzag_is_followed_and_waypoints_switch_at_the_acceptance_radius() -> None:
    model = OwnShipModel(ShipState(0.0, 0.0, 0.0, SPEED), ManoeuvringParameters(400.0, 10.0))
    controller = LosController(lookahead_m=500.0)
    controller.set_waypoints(ZIGZAG, 0.0, 0.0)
    log = _sail(model, controller)
    progress = [p for p, _ in log]
    assert progress[-1].finished and progress[-1].waypoints_reached == len(ZIGZAG)
    targets = [p.target_index for p in progress]
    assert targets == sorted(targets) and set(targets) == {1, 2, 3}  # in order, none skipped
    for i in range(1, len(progress)):
        if targets[i] != targets[i - 1]:  # a switch: the ship was inside the radius of the previous one
            n, e, radius = ZIGZAG[targets[i - 1]]
            state = log[i][1]
            assert math.hypot(state.north - n, state.east - e) <= radius
    last = log[-1][1]
    assert math.hypot(last.north - ZIGZAG[-1][0], last.east - ZIGZAG[-1][1]) <= ZIGZAG[-1][2]
    # Late on every leg, long after the turn onto it, the ship is back on the track line.
    late = [p for p in progress if 500.0 < p.distance_to_waypoint < 900.0]
    assert {p.target_index for p in late} == {1, 2, 3}
    assert max(abs(p.cross_track_error) for p in late) < 15.0
    remaining = [p.distance_remaining for p in progress]
    route_length = sum(math.dist(a[:2], b[:2]) for a, b in zip(ZIGZAG, ZIGZAG[1:], strict=False))
    assert remaining[0] == pytest.approx(route_length)
    assert all(later < earlier for earlier, later in zip(remaining, remaining[100::100], strict=False))


def test_waypoint_missed_by_its_circle_switches_at_its_normal_plane() -> None:
    """The ship starts 300 m beside the track: it passes W1 outside its 10 m circle."""
    model = OwnShipModel(ShipState(0.0, 300.0, 0.0, SPEED), ManoeuvringParameters(300.0))
    controller = LosController(lookahead_m=2000.0)  # a long lookahead converges slowly
    controller.set_waypoints([(0.0, 0.0, 10.0), (800.0, 0.0, 10.0), (800.0, 2000.0, 10.0)], 0.0, 300.0)
    log = _sail(model, controller)
    switch = next(i for i, (p, _) in enumerate(log) if p.target_index == 2)
    state = log[switch][1]
    assert state.north >= 800.0 and math.hypot(state.north - 800.0, state.east) > 10.0
    assert log[-1][0].finished


def test_replan_mid_way_resumes_on_the_nearest_leg() -> None:
    model = OwnShipModel(ShipState(0.0, 0.0, 0.0, SPEED), ManoeuvringParameters(300.0))
    controller = LosController(lookahead_m=400.0)
    controller.set_waypoints([(0.0, 0.0, 50.0), (5000.0, 0.0, 50.0)], 0.0, 0.0)
    for _ in range(300):  # about 1.8 km north
        model.step(DT, controller.update(model.state.north, model.state.east).desired_course)
    here = model.state
    # The new plan starts where the ship was 500 m ago and bends east after the ship's position.
    new_plan = [
        (here.north - 500.0, 0.0, 50.0),
        (here.north + 1000.0, 300.0, 50.0),
        (here.north + 3000.0, 300.0, 50.0),
    ]
    controller.set_waypoints(new_plan, here.north, here.east)
    first = controller.update(here.north, here.east)
    assert first.target_index == 1 and not first.finished
    assert 0.0 < first.desired_course < math.pi / 2  # ahead and to starboard, not back to the start
    log = _sail(model, controller)
    assert log[-1][0].finished and log[-1][0].waypoints_reached == 3
    # A second replan whose nearest leg is its last one.
    controller.set_waypoints(
        [(0.0, 0.0, 10.0), (100.0, 0.0, 10.0), (here.north + 2900.0, 300.0, 50.0)], here.north, 300.0
    )
    assert controller.update(here.north, 300.0).target_index == 2


def test_single_waypoint_route_starts_at_the_ship() -> None:
    model = OwnShipModel(ShipState(0.0, 0.0, 0.0, SPEED), ManoeuvringParameters(200.0))
    controller = LosController(lookahead_m=300.0)
    controller.set_waypoints([Waypoint(0.0, 1500.0, 30.0)], 0.0, 0.0)
    assert controller.update(0.0, 0.0).desired_course == pytest.approx(math.pi / 2)
    log = _sail(model, controller)
    assert log[-1][0].finished and log[-1][0].waypoints_reached == 1


def test_objects_with_waypoint_attributes_are_accepted() -> None:
    class Msg:
        north, east, acceptance_radius = 1.0, 2.0, 3.0

    assert as_waypoints([Msg()]) == [Waypoint(1.0, 2.0, 3.0)]


@pytest.mark.parametrize(
    "waypoints", [[], [(0.0, 0.0)], [(0.0, math.nan, 1.0)], [(0.0, 0.0, -1.0)], [("a", 0.0, 1.0)]]
)
def test_bad_waypoints_are_refused(waypoints) -> None:
    with pytest.raises(ValueError):
        LosController(100.0).set_waypoints(waypoints, 0.0, 0.0)


def test_update_before_any_route_and_bad_lookahead() -> None:
    with pytest.raises(RuntimeError):
        LosController(100.0).update(0.0, 0.0)
    with pytest.raises(ValueError):
        LosController(0.0)
