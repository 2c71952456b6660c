"""A density grid expressed in the navigable area's map frame.

The chart and the grid may be made around different geodetic origins. Two azimuthal-equidistant
frames around different origins differ by more than a translation: their norths are turned against
each other by the meridians' convergence (about the longitude difference times sin(latitude)) and
their scales differ slightly, so a shift alone is tens of metres off at 10 km (23-33 m with origins
10 km apart at 55.5 N). The grid is therefore resampled: every cell centre of a lattice of the same
resolution in the chart's frame is mapped exactly (through geodetic coordinates, pyproj) into the
grid's frame and F is read there, bilinear as the grid's own lookups are. F at any place is then
what the original grid gives at that place, up to one more bilinear interpolation between cells.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.ndimage import map_coordinates

from garrt_enc.local_frame import LocalFrame
from garrt_planner.density.grid import DensityGrid

SAME_ORIGIN_M = 0.01
# A grid's footprint in another frame is its own size turned and, far from that frame's origin,
# stretched: a bounding lattice of more than this many times the grid's cells means the grid lies
# across the far side of the Earth from the chart, where no azimuthal-equidistant frame holds it.
MAX_LATTICE_GROWTH = 8
# The frame-to-frame map is smooth (its second derivative is about distance / R_earth^2), so it is
# computed exactly every EXACT_EVERY_CELLS cells and interpolated bilinearly between: micrometres off.
EXACT_EVERY_CELLS = 16


def in_frame(grid: DensityGrid, frame: LocalFrame) -> DensityGrid:
    """`grid` resampled onto a lattice in `frame` covering its whole footprint (the grid itself when
    both share the origin). Cells outside the original grid are 0, as its lookups are there.
    Raises ValueError for a grid that lies too far from `frame`'s origin to be held in it."""
    east, north = frame.to_local(grid.origin_lon, grid.origin_lat)
    if abs(float(east)) < SAME_ORIGIN_M and abs(float(north)) < SAME_ORIGIN_M:
        return grid
    source = LocalFrame(grid.origin_lat, grid.origin_lon)
    footprint_east, footprint_north = _footprint(grid, source, frame)
    res = grid.resolution_m
    east0, north0 = (
        math.floor(footprint_east.min() / res) * res,
        math.floor(footprint_north.min() / res) * res,
    )
    rows = math.ceil((footprint_north.max() - north0) / res) + 1
    cols = math.ceil((footprint_east.max() - east0) / res) + 1
    if rows * cols > MAX_LATTICE_GROWTH * grid.rows * grid.cols + 1024:
        raise ValueError(
            f"a density grid around {grid.origin_lat:.4f}, {grid.origin_lon:.4f} spans {rows} x {cols} cells in "
            f"the frame around {frame.origin_lat:.4f}, {frame.origin_lon:.4f}: it lies too far from the chart"
        )
    source_east, source_north = _lattice_in_source(frame, source, east0, north0, res, rows, cols)
    return dataclasses.replace(
        grid,
        origin_lat=frame.origin_lat,
        origin_lon=frame.origin_lon,
        north0=north0,
        east0=east0,
        values=grid.values_at(source_east, source_north).astype(np.float32),
        metadata={**grid.metadata, "resampled_from_origin_deg": [grid.origin_lat, grid.origin_lon]},
    )


def _footprint(grid: DensityGrid, source: LocalFrame, frame: LocalFrame) -> tuple[np.ndarray, np.ndarray]:
    """The grid's outermost cell centres in `frame`."""
    east, north = grid.east, grid.north
    border_east = np.concatenate([east, east, np.full(north.size, east[0]), np.full(north.size, east[-1])])
    border_north = np.concatenate([np.full(east.size, north[0]), np.full(east.size, north[-1]), north, north])
    return frame.to_local(*source.to_geodetic(border_east, border_north))


def _lattice_in_source(
    frame: LocalFrame, source: LocalFrame, east0: float, north0: float, res: float, rows: int, cols: int
) -> tuple[np.ndarray, np.ndarray]:
    """(rows, cols) source-frame coordinates of the lattice's cell centres in `frame`."""
    node_rows = np.unique(np.append(np.arange(0, rows, EXACT_EVERY_CELLS), rows - 1))
    node_cols = np.unique(np.append(np.arange(0, cols, EXACT_EVERY_CELLS), cols - 1))
    node_east, node_north = np.meshgrid(east0 + res * node_cols, north0 + res * node_rows)
    exact_east, exact_north = source.to_local(*frame.to_geodetic(node_east, node_north))
    at = np.meshgrid(
        np.interp(np.arange(rows), node_rows, np.arange(node_rows.size)),
        np.interp(np.arange(cols), node_cols, np.arange(node_cols.size)),
        indexing="ij",
    )
    return map_coordinates(exact_east, at, order=1, mode="nearest"), map_coordinates(
        exact_north, at, order=1, mode="nearest"
    )
