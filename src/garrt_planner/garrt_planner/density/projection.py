"""Geodetic positions -> the local frame, fast: the exact projection tabulated over the region.

PROJ's ellipsoidal azimuthal equidistant projection costs about 0.8 us a point, more than parsing a
CSV row. The map is smooth over a region of a few degrees, so it is tabulated at nodes over the
region (exact values from PROJ) and interpolated bilinearly; the table is refined until its error
between nodes (where bilinear interpolation is worst) is below TOLERANCE_M; a region too large for
that keeps the exact projection. Both the
in-memory and the streaming density project through it, so they bin the same coordinates.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from garrt_enc.local_frame import LocalFrame

TOLERANCE_M = 0.001  # far below AIS position precision (1e-5 deg in the CSV exports, ~1 m)
NODES_PER_DEGREE = 64  # first try, then refined along each axis until the tolerance is met
MAX_TABLE_NODES = 2**21  # beyond this (regions of many degrees) the exact projection is used


class RegionProjection:
    """frame.to_local for positions inside bbox_deg (lon_min, lat_min, lon_max, lat_max), within 1 mm."""

    east: np.ndarray | None  # the tables (rows along lat, cols along lon); None: exact projection

    def __init__(self, frame: LocalFrame, bbox_deg: tuple[float, float, float, float]) -> None:
        self.frame = frame
        self.lon0, self.lat0, lon1, lat1 = bbox_deg
        per_degree = [NODES_PER_DEGREE, NODES_PER_DEGREE]  # along lat, along lon: refined separately
        while True:
            rows = max(2, math.ceil((lat1 - self.lat0) * per_degree[0]) + 1)
            cols = max(2, math.ceil((lon1 - self.lon0) * per_degree[1]) + 1)
            if rows * cols > MAX_TABLE_NODES:
                self.east = self.north = None
                self.error_m = 0.0
                return
            self.dlat, self.dlon = (lat1 - self.lat0) / (rows - 1), (lon1 - self.lon0) / (cols - 1)
            lon, lat = np.meshgrid(
                self.lon0 + self.dlon * np.arange(cols), self.lat0 + self.dlat * np.arange(rows)
            )
            self.east, self.north = frame.to_local(lon, lat)
            errors = self._worst_errors()
            self.error_m = max(errors)
            if self.error_m < TOLERANCE_M:
                return
            for axis, error in enumerate(errors):  # bilinear error goes with the square of the spacing
                if error >= TOLERANCE_M / 4:
                    per_degree[axis] = math.ceil(
                        per_degree[axis] * min(8.0, math.sqrt(4 * error / TOLERANCE_M))
                    )

    def _worst_errors(self) -> tuple[float, float]:
        """The largest interpolation error between nodes along lat and along lon (at the midpoints
        of a sample of cell edges, where bilinear interpolation is worst)."""
        rows, cols = self.east.shape
        r = np.unique(np.linspace(0, rows - 2, min(rows - 1, 48)).round())
        c = np.unique(np.linspace(0, cols - 2, min(cols - 1, 48)).round())
        errors = []
        for dr, dc in ((0.5, 0.0), (0.0, 0.5)):
            rr, cc = np.meshgrid(r + dr, c + dc)
            lon, lat = self.lon0 + cc.ravel() * self.dlon, self.lat0 + rr.ravel() * self.dlat
            exact_e, exact_n = self.frame.to_local(lon, lat)
            east, north = self.to_local(lon, lat)
            errors.append(float(max(np.abs(east - exact_e).max(), np.abs(north - exact_n).max())))
        return errors[0], errors[1]

    def to_local(self, lon: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(east, north) in metres of positions in the region (outside it: the nearest edge's map)."""
        if self.east is None:
            return self.frame.to_local(lon, lat)
        rows, cols = self.east.shape
        r = (np.asarray(lat, float) - self.lat0) / self.dlat
        c = (np.asarray(lon, float) - self.lon0) / self.dlon
        np.clip(r, 0.0, rows - 1.0, out=r)
        np.clip(c, 0.0, cols - 1.0, out=c)
        r0 = np.minimum(r.astype(np.intp), rows - 2)
        c0 = np.minimum(c.astype(np.intp), cols - 2)
        r -= r0
        c -= c0
        corner = r0 * cols + c0
        result = []
        for table in (self.east.reshape(-1), self.north.reshape(-1)):
            a, b = table[corner], table[corner + 1]
            top = a + (b - a) * c
            a, b = table[corner + cols], table[corner + cols + 1]
            result.append(top + (a + (b - a) * c - top) * r)
        return result[0], result[1]


@lru_cache(maxsize=8)
def region_projection(
    origin_lat: float, origin_lon: float, bbox_deg: tuple[float, float, float, float]
) -> RegionProjection:
    """The RegionProjection of a frame and region, built once per process (a second for a region of
    several degrees) and shared by every block, piece and grid that needs it."""
    return RegionProjection(LocalFrame(origin_lat, origin_lon), tuple(bbox_deg))
