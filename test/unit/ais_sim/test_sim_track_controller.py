"""LOS track controller: zig-zag following, waypoint switching, replanning."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from garrt_ais_sim.ship.track_controller import LosController, Waypoint, as_waypoints, wheel_over_radii
from garrt_ais_sim.ship.vessel_model import ManoeuvringParameters, OwnShipModel, ShipState
from garrt_planner.encounter.kinematics import OwnShip
from garrt_planner.search.motion_validator import default_cross_track_allowance

SPEED = 6.0
DT = 1.0


def _sail(model: OwnShipModel, controller: LosController, max_steps: int = 5000) -> list:
    """Steer until the route is finished; returns (progress, state before the update) per step."""
    log = []
    for _ in range(max_steps):
        progress = controller.update(model.state.north, model.state.east, model.state.speed)
        log.append((progress, model.state))
        if progress.finished:
            break
        model.step(DT, progress.desired_course, progress.yaw_rate_feedforward)
    return log


ZIGZAG = [(0.0, 0.0), (2000.0, 1000.0), (4000.0, -1000.0), (6000.0, 1000.0)]
RADIUS, NOMOTO_S = 400.0, 10.0


def _fillet_track(points: list, radius: float) -> shapely.LineString:
    """The contract's track drawn here by hand: each corner's fillet of the radius between its tangent points."""
    pts = np.array(points)
    out = [pts[0]]
    for i in range(1, len(pts) - 1):
        u_in = (pts[i] - pts[i - 1]) / np.linalg.norm(pts[i] - pts[i - 1])
        u_out = (pts[i + 1] - pts[i]) / np.linalg.norm(pts[i + 1] - pts[i])
        turn = math.atan2(
            u_in[0] * u_out[1] - u_in[1] * u_out[0], u_in @ u_out
        )  # (north, east): + to starboard
        d = radius * math.tan(abs(turn) / 2)
        start = pts[i] - d * u_in
        normal = np.array([-u_in[1], u_in[0]]) * math.copysign(1.0, turn)  # towards the centre
        centre = start + radius * normal
        a0 = math.atan2(
            (start - centre)[1], (start - centre)[0]
        )  # bearing from the centre, clockwise from north
        for phi in np.linspace(0.0, turn, 60):  # a starboard turn sweeps the bearing clockwise
            out.append(centre + radius * np.array([math.cos(a0 + phi), math.sin(a0 + phi)]))
    out.append(pts[-1])
    return shapely.LineString(np.array(out)[:, ::-1])  # (east, north)


def test_zigzag_follows_the_fillets_and_turns_at_the_wheel_over_points() -> None:
    model = OwnShipModel(
        ShipState(0.0, 0.0, math.atan2(1000.0, 2000.0), SPEED), ManoeuvringParameters(RADIUS, NOMOTO_S)
    )
    controller = LosController(lookahead_m=500.0, turn_lead_s=NOMOTO_S)
    radii = wheel_over_radii(np.array(ZIGZAG), RADIUS)
    controller.set_waypoints(np.column_stack([ZIGZAG, radii]), 0.0, 0.0)
    log = _sail(model, controller)
    progress = [p for p, _ in log]
    assert progress[-1].finished and progress[-1].waypoints_reached == len(ZIGZAG)
    targets = [p.target_index for p in progress]
    assert targets == sorted(targets) and set(targets) == {1, 2, 3}  # in order, none skipped
    for i in range(1, len(progress)):
        if targets[i] != targets[i - 1] and targets[i - 1] < 3:  # the turn at waypoint k begins
            k = targets[i - 1]
            leg = np.subtract(ZIGZAG[k], ZIGZAG[k - 1])
            along = np.dot(
                np.subtract((log[i][1].north, log[i][1].east), ZIGZAG[k - 1]), leg / np.linalg.norm(leg)
            )
            assert abs(along - (np.linalg.norm(leg) - radii[k])) <= SPEED * DT  # at its wheel-over point
    # the track it sails is the contract's, within the cross-track allowance the planner keeps clear
    track = _fillet_track(ZIGZAG, RADIUS)
    sailed = shapely.points([(s.east, s.north) for _, s in log])
    ship = OwnShip(0.0, 0.0, 0.0, SPEED, 100.0, turning_radius=RADIUS, yaw_time_constant_s=NOMOTO_S)
    assert shapely.distance(track, sailed).max() <= default_cross_track_allowance(ship)
    remaining = [p.distance_remaining for p in progress]
    assert remaining[0] == pytest.approx(track.length, rel=1e-3)
    assert all(later < earlier for earlier, later in zip(remaining, remaining[100::100], strict=False))


def test_a_ship_off_the_track_turns_when_it_passes_the_wheel_over_point_abeam() -> None:
    """The ship starts 300 m beside the track: the turn at W1 begins abeam of its wheel-over point."""
    model = OwnShipModel(ShipState(0.0, 300.0, 0.0, SPEED), ManoeuvringParameters(300.0))
    controller = LosController(lookahead_m=2000.0)  # a long lookahead converges slowly
    controller.set_waypoints([(0.0, 0.0, 0.0), (800.0, 0.0, 10.0), (800.0, 2000.0, 0.0)], 0.0, 300.0)
    log = _sail(model, controller)
    switch = next(i for i, (p, _) in enumerate(log) if p.target_index == 2)
    assert 790.0 <= log[switch][1].north <= 790.0 + SPEED * DT  # wheel-over point 10 m before W1
    assert log[-1][0].finished


def test_replan_mid_way_resumes_on_the_nearest_leg() -> None:
    model = OwnShipModel(ShipState(0.0, 0.0, 0.0, SPEED), ManoeuvringParameters(300.0))
    controller = LosController(lookahead_m=400.0)
    controller.set_waypoints([(0.0, 0.0, 50.0), (5000.0, 0.0, 50.0)], 0.0, 0.0)
    for _ in range(300):  # about 1.8 km north
        model.step(DT, controller.update(model.state.north, model.state.east, SPEED).desired_course)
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


def test_a_first_or_last_leg_gives_its_one_turn_all_of_its_length():
    """A 120 deg turn at R 300 m wheels over R tan 60 deg = 519.6 m before the corner. A first leg of
    600 m and a last leg of 700 m have no turn at their other end: the full 519.6 m fits. A middle leg
    of 800 m between two such turns gives each half of it, 400 m."""
    radius = 300.0
    wheel_over = radius * math.tan(math.radians(60.0))
    one_turn = np.array([[0.0, 0.0], [600.0, 0.0], [600.0 - 350.0, 700.0 * math.sin(math.radians(120.0))]])
    assert wheel_over_radii(one_turn, radius)[1] == pytest.approx(wheel_over)
    two_turns = np.array([[0.0, 0.0], [2000.0, 0.0], [2000.0 - 400.0, 800.0 * math.sin(math.radians(120.0))],
                          [2000.0 - 400.0 + 2000.0, 800.0 * math.sin(math.radians(120.0))]])  # fmt: skip
    assert wheel_over_radii(two_turns, radius)[1:3] == pytest.approx([400.0, 400.0])
