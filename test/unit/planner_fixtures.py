"""Shared problems for the planner tests: small synthetic waters built from shapely polygons."""

from __future__ import annotations

import math

import numpy as np
import shapely

from garrt_enc.area.navigable_area import NavigableArea
from garrt_enc.local_frame import LocalFrame
from garrt_planner.density.grid import DensityGrid
from garrt_planner.encounter.kinematics import OwnShip, Vessel
from garrt_planner.planning.problem import PlannerParameters, PlanningProblem
from garrt_planner.search.search_types import SearchParameters
from garrt_planner.verification.check import TrackCheck, check_simulated, verify_waypoints
from garrt_planner.verification.rules import RuleParameters
from garrt_planner.verification.ship import ship_from_record, target_from_record

FRAME = LocalFrame(55.5, 10.5)
KNOT = 1852.0 / 3600.0


def channel_area(width: float = 2000.0, length: float = 12000.0, island: bool = True) -> NavigableArea:
    """A straight north-south channel, optionally with an island (land) off its west bank."""
    water = shapely.box(0.0, 0.0, width, length)
    if island:
        water = water.difference(shapely.box(0.0, 5000.0, 0.6 * width, 6000.0))
    return NavigableArea.from_geometry(water, FRAME, draught_m=9.0, clearance_m=0.5, source="test channel")


def own_ship(east=1000.0, north=300.0, course_deg=0.0, speed_kn=12.0, turning_radius=400.0) -> OwnShip:
    return OwnShip(east, north, math.radians(course_deg), speed_kn * KNOT, 180.0, 0, 9.0, turning_radius)


def target(east, north, course_deg, speed_kn, length=150.0, mmsi=1) -> Vessel:
    return Vessel(east, north, math.radians(course_deg), speed_kn * KNOT, length, mmsi)


def lane_density(area: NavigableArea, lane_east: float, sigma: float = 150.0) -> DensityGrid:
    """A density F = 1 along a north-south lane at `lane_east`, Gaussian across it."""
    res = 25.0
    x0, y0, x1, y1 = area.geometry.bounds
    east = np.arange(x0 - 200.0, x1 + 200.0, res)
    north = np.arange(y0 - 200.0, y1 + 200.0, res)
    values = np.exp(-0.5 * ((east[None, :] - lane_east) / sigma) ** 2) * np.ones((len(north), 1))
    return DensityGrid(
        FRAME.origin_lat, FRAME.origin_lon, north[0], east[0], res, values, sigma, sigma, 9.0, 1000
    )


def params(iterations=3000, w1=1.0, w2=1.0, seed=1, step=300.0, **search) -> PlannerParameters:
    return PlannerParameters(
        w1=w1,
        w2=w2,
        search=SearchParameters(
            step_m=step, max_iterations=iterations, time_budget_s=None, seed=seed, **search
        ),
    )


def problem(area, own, goal, targets=(), density=None, plan_without_risk=True, **more) -> PlanningProblem:
    return PlanningProblem(
        area, own, goal, list(targets), density, plan_without_risk=plan_without_risk, **more
    )


def sailed(result, speed: float, spacing_m: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """(east, north) positions along the track a ship sails through the plan's waypoints (rebuilt from
    the waypoints by garrt_ais_sim's contract geometry, not the planner's) and their times."""
    from garrt_ais_sim.ship.track_geometry import sample_track, waypoint_track

    north_east, along = sample_track(waypoint_track(result.waypoint_rows), spacing_m)
    return north_east[:, ::-1], along / speed


def polyline_rows(points) -> np.ndarray:
    """(k, 3) waypoint rows [north, east, 0] of an (east, north) polyline: corners turned on the spot."""
    points = np.asarray(points, float)
    return np.column_stack([points[:, 1], points[:, 0], np.zeros(len(points))])


def assert_verified(prob: PlanningProblem, result) -> None:
    """The independent verifier finds nothing wrong with the plan: its swept track at half the beam in
    the water, its turns no tighter than the turning radius, clear of the targets."""
    assert result.waypoints, result.message
    check = verified(result.waypoint_rows, prob.own_ship, prob.goal, prob.area.geometry, prob.targets,
                     result.status.name)  # fmt: skip
    assert check.violations == [], [str(v) for v in check.violations]


def verified(rows, own, goal, water, targets=(), status="SUCCESS", rules: RuleParameters | None = None,
             allowance_m: float | None = None) -> TrackCheck:  # fmt: skip
    """The independent verifier's check of waypoint rows, the planner's ship and targets translated
    into its own records (the scenario's allowance: `allowance_m`, None for the documented default)."""
    ship = ship_from_record(own, allowance_m)
    return verify_waypoints(rows, ship, goal, water, [target_from_record(t) for t in targets], status, rules)


def simulated(rows, own, water, allowance_m: float | None = None) -> TrackCheck:
    """The verifier's simulated own ship through the waypoint rows."""
    return check_simulated(rows, ship_from_record(own, allowance_m), water)
