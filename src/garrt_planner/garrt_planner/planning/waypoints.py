"""From a tree path to the waypoints W_i = (N_i, E_i, R_i) a track controller follows.

The path is first shortened greedily by line of sight: from each kept vertex, jump to the farthest
later vertex whose direct leg keeps the whole path feasible (water, target domains at the new
times, passing sides, turns) and costs no more than the part it replaces. The acceptance radius of a
waypoint is the wheel-over distance of its turn, at least `MIN_ACCEPTANCE_LENGTHS` ship lengths.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from garrt_enc.local_frame import LocalFrame
from garrt_planner.search.motion_validator import Feasibility, turn_wheel_overs
from garrt_planner.search.objective import PathCost

MIN_ACCEPTANCE_LENGTHS = 2.0  # smallest acceptance radius, in own-ship lengths


@dataclass(frozen=True)
class Waypoint:
    north: float  # [m]
    east: float  # [m]
    acceptance_radius: float  # [m]
    lat: float  # [deg]
    lon: float  # [deg]


def shorten(
    points: np.ndarray, feasibility: Feasibility, cost: PathCost, deadline: float | None = None
) -> np.ndarray:
    """Greedy line-of-sight shortcuts that keep the path feasible and never raise its cost.

    Past `deadline` (a time.perf_counter() value) it stops: the path so far is feasible.
    """
    path = np.asarray(points, float)

    i = 0
    while i < len(path) - 2:
        for j in range(len(path) - 1, i + 1, -1):
            # checked per shortcut: one pass over j costs tens of milliseconds on a long path
            if deadline is not None and time.perf_counter() >= deadline:
                return path
            replaced = cost.path_cost(path[i : j + 1])
            direct = float(cost.edge_costs(path[i], path[j])[0])
            if direct > replaced or not feasibility.in_water(path[i], path[j])[0]:
                continue
            candidate = np.vstack([path[: i + 1], path[j:]])
            if feasibility.path(candidate):
                path = candidate
                break
        i += 1
    return path


def acceptance_radii(
    points: np.ndarray, initial_course: float, turning_radius: float, length: float
) -> np.ndarray:
    """max(R_min * tan(dchi / 2), MIN_ACCEPTANCE_LENGTHS * L) at each waypoint."""
    wheel_over = turn_wheel_overs(np.asarray(points, float), initial_course, turning_radius)
    return np.maximum(wheel_over, MIN_ACCEPTANCE_LENGTHS * length)


def make_waypoints(
    points: np.ndarray, frame: LocalFrame, initial_course: float, turning_radius: float, length: float
) -> list[Waypoint]:
    points = np.asarray(points, float)
    radii = acceptance_radii(points, initial_course, turning_radius, length)
    lon, lat = frame.to_geodetic(points[:, 0], points[:, 1])
    return [
        Waypoint(float(n), float(e), float(r), float(la), float(lo))
        for (e, n), r, la, lo in zip(points, radii, np.atleast_1d(lat), np.atleast_1d(lon), strict=True)
    ]
