"""The waypoints W_i = (N_i, E_i, R_i) a track controller follows, from a plan's track.

The points are the track's corners and R_i their wheel-over distances (see planning/track.py for the
contract); each waypoint also carries its geodetic position for ECDIS and the plan file.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from garrt_enc.local_frame import LocalFrame
from garrt_planner.planning.track import track_corners
from garrt_planner.search.steering import Curves


@dataclass(frozen=True)
class Waypoint:
    north: float  # [m]
    east: float  # [m]
    acceptance_radius: float  # [m] the wheel-over distance of the turn at this waypoint
    lat: float  # [deg]
    lon: float  # [deg]


def make_waypoints(track: Curves, frame: LocalFrame) -> list[Waypoint]:
    """The corners of a track as waypoints."""
    points, wheel_over = track_corners(track)
    lon, lat = frame.to_geodetic(points[:, 0], points[:, 1])
    return [
        Waypoint(float(n), float(e), float(r), float(la), float(lo))
        for (e, n), r, la, lo in zip(points, wheel_over, np.atleast_1d(lat), np.atleast_1d(lon), strict=True)
    ]
