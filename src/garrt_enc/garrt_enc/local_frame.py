"""The local "map" frame: metres north and east of a geodetic origin.

An azimuthal equidistant projection centred on the origin keeps distances and bearings from the
origin exact and is within 0.1 % elsewhere over a harbour approach (tens of km).
Arrays are (east, north) in shapely order: x = east, y = north, as REP-103 does.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pyproj import Transformer
from shapely.geometry.base import BaseGeometry

MAP_FRAME_ID = "map"  # the frame_id this frame goes by in ROS messages, unless a node is told otherwise


@dataclass(frozen=True)
class LocalFrame:
    """A local tangent frame around (origin_lat, origin_lon) in degrees WGS84."""

    origin_lat: float
    origin_lon: float
    _forward: Transformer = field(init=False, repr=False, compare=False)
    _inverse: Transformer = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # plain floats: a numpy scalar's repr ("np.float64(...)") is not a valid PROJ value
        object.__setattr__(self, "origin_lat", float(self.origin_lat))
        object.__setattr__(self, "origin_lon", float(self.origin_lon))
        if not (np.isfinite(self.origin_lat) and np.isfinite(self.origin_lon)):
            raise ValueError(f"origin must be finite, got {self.origin_lat}, {self.origin_lon}")
        if not (-90.0 < self.origin_lat < 90.0 and -180.0 <= self.origin_lon <= 180.0):
            raise ValueError(f"origin out of range: lat {self.origin_lat}, lon {self.origin_lon}")
        proj = (
            f"+proj=aeqd +lat_0={self.origin_lat!r} +lon_0={self.origin_lon!r} "
            "+x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs"
        )
        object.__setattr__(self, "_forward", Transformer.from_crs("EPSG:4326", proj, always_xy=True))
        object.__setattr__(self, "_inverse", Transformer.from_crs(proj, "EPSG:4326", always_xy=True))

    @property
    def proj_string(self) -> str:
        return self._forward.target_crs.to_proj4()

    def to_local(self, lon: np.ndarray | float, lat: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Geodetic lon/lat in degrees -> (east, north) in metres."""
        east, north = self._forward.transform(np.asarray(lon, float), np.asarray(lat, float))
        return np.asarray(east), np.asarray(north)

    def to_geodetic(
        self, east: np.ndarray | float, north: np.ndarray | float
    ) -> tuple[np.ndarray, np.ndarray]:
        """(east, north) in metres -> geodetic (lon, lat) in degrees."""
        lon, lat = self._inverse.transform(np.asarray(east, float), np.asarray(north, float))
        return np.asarray(lon), np.asarray(lat)

    def geometry_to_local(self, geometry: BaseGeometry) -> BaseGeometry:
        """A shapely geometry in lon/lat -> the same geometry in (east, north) metres."""
        import shapely

        return shapely.transform(geometry, lambda xy: np.column_stack(self.to_local(xy[:, 0], xy[:, 1])))

    def geometry_to_geodetic(self, geometry: BaseGeometry) -> BaseGeometry:
        """A shapely geometry in (east, north) metres -> the same geometry in lon/lat."""
        import shapely

        return shapely.transform(geometry, lambda xy: np.column_stack(self.to_geodetic(xy[:, 0], xy[:, 1])))
