"""A density grid expressed in the navigable area's map frame.

The chart and the grid may be made around different geodetic origins. Over a harbour approach the
two azimuthal-equidistant frames differ by a translation to within about 1e-5 of the distance from
the origins (a few decimetres at 20 km), well under a grid cell, so the grid is shifted, not resampled.
"""

from __future__ import annotations

import dataclasses

from garrt_enc.local_frame import LocalFrame
from garrt_planner.density.grid import DensityGrid

SAME_ORIGIN_M = 0.01


def in_frame(grid: DensityGrid, frame: LocalFrame) -> DensityGrid:
    east, north = frame.to_local(grid.origin_lon, grid.origin_lat)
    if abs(float(east)) < SAME_ORIGIN_M and abs(float(north)) < SAME_ORIGIN_M:
        return grid
    return dataclasses.replace(
        grid,
        origin_lat=frame.origin_lat,
        origin_lon=frame.origin_lon,
        east0=grid.east0 + float(east),
        north0=grid.north0 + float(north),
    )
