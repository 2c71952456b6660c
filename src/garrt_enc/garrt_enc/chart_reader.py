"""Read the layers a navigable area needs from S-57 cells, GeoPackages or GeoJSON files.

Every format goes through one reader: GDAL (via pyogrio) opens the file, and layers are looked up by
their S-57 object class names: DEPARE and DRGARE (depth areas, DRVAL1), LNDARE (land), OBSTRN,
WRECKS and UWTROC (hazards, VALSOU). S-57 cells are opened with their update files (.001, .002, ...)
applied. In a file without DEPARE/DRGARE (e.g. a GeoJSON of depth polygons) the one layer that is
not land or a hazard holds the depth areas, with the depth in `depth_attribute`. Coordinates are returned in WGS84 lon/lat.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyogrio
import shapely
from pyogrio import raw
from pyogrio.errors import DataLayerError, DataSourceError
from pyproj import CRS, Transformer

from garrt_enc.errors import InputError

# GDAL S-57 driver open options (the same keys as the OGR_S57_OPTIONS configuration option):
# apply the cell's update files, one point per sounding with its depth, no raw primitive layers.
S57_OPEN_OPTIONS = {
    "UPDATES": "APPLY",
    "SPLIT_MULTIPOINT": "ON",
    "ADD_SOUNDG_DEPTH": "ON",
    "RETURN_PRIMITIVES": "OFF",
    "RETURN_LINKAGES": "OFF",
    "LNAM_REFS": "ON",
    "RECODE_BY_DSSI": "ON",
}
DEPTH_AREA_LAYERS = ("DEPARE", "DRGARE")  # depth areas and dredged areas, both with DRVAL1
LAND_LAYER = "LNDARE"
HAZARD_LAYERS = ("OBSTRN", "WRECKS", "UWTROC")  # obstructions, wrecks, underwater rocks, with VALSOU
S57_CELL_SUFFIX = re.compile(r"\.\d{3}$")  # base cell .000; updates .001 ... are found by GDAL


@dataclass(frozen=True)
class ChartData:
    """The chart layers as plain shapely arrays in WGS84 lon/lat, one entry per feature part."""

    depth_areas: np.ndarray  # Polygons
    drval1: np.ndarray  # minimum depth of each depth area, m (NaN: unknown)
    depth_layers: np.ndarray  # "DEPARE" or "DRGARE" (or the file's layer name) per depth area
    land: np.ndarray  # Polygons, LineStrings and Points of land
    hazards: np.ndarray  # Points, LineStrings and Polygons of obstructions, wrecks and rocks
    valsou: np.ndarray  # value of sounding over each hazard, m (NaN: unknown)
    hazard_layers: np.ndarray  # "OBSTRN", "WRECKS" or "UWTROC" per hazard
    sources: tuple[str, ...]

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(lon_min, lat_min, lon_max, lat_max) of the depth areas and land."""
        return tuple(shapely.total_bounds(np.concatenate([self.depth_areas, self.land])))

    def layer_counts(self) -> dict[str, int]:
        """Number of feature parts per layer name."""
        names = np.concatenate([self.depth_layers, self.hazard_layers, np.full(len(self.land), LAND_LAYER)])
        values, counts = np.unique(names.astype(str), return_counts=True)
        return dict(zip(values.tolist(), counts.tolist(), strict=True))


def read_charts(paths: list[str | Path] | str | Path, depth_attribute: str = "DRVAL1") -> ChartData:
    """Read one or more chart files (S-57 cells .000, GeoPackage, GeoJSON, ...) into one ChartData.

    Raises InputError for a missing file, a file GDAL cannot read, or a file without depth areas.
    """
    paths = [paths] if isinstance(paths, str | Path) else list(paths)
    if not paths:
        raise InputError("no chart file given")
    parts = [_read_one(Path(p), depth_attribute) for p in paths]
    return ChartData(
        *(np.concatenate([part[k] for part in parts]) for k in range(7)),
        sources=tuple(str(p) for p in paths),
    )


def _read_one(path: Path, depth_attribute: str) -> tuple[np.ndarray, ...]:
    if not path.is_file():
        raise InputError(f"chart file not found: {path}")
    is_s57 = bool(S57_CELL_SUFFIX.search(path.name))
    options = S57_OPEN_OPTIONS if is_s57 else {}
    try:
        layers = set(pyogrio.list_layers(path)[:, 0].tolist())
    except (DataSourceError, DataLayerError) as error:
        raise InputError(f"{path}: not a readable chart ({_first_line(error)})") from error
    depth_names = [name for name in DEPTH_AREA_LAYERS if name in layers]
    others = sorted(layers - {LAND_LAYER, *HAZARD_LAYERS})
    if not depth_names:
        if len(others) != 1 or is_s57:
            raise InputError(
                f"{path}: no depth area layer ({', '.join(DEPTH_AREA_LAYERS)}, or one other layer "
                f"beside land and hazards) in {sorted(layers)}"
            )
        depth_names = others  # a file of depth polygons, e.g. GeoJSON, with optional S-57 named layers
    reader = _LayerReader(path, options, repair=is_s57)
    depth = [reader.read(name, depth_attribute, polygons_only=True) for name in depth_names]
    land = reader.read(LAND_LAYER, None) if LAND_LAYER in layers else _empty()
    hazards = [reader.read(name, "VALSOU") for name in HAZARD_LAYERS if name in layers]
    depth_geoms, drval1, depth_layers = (np.concatenate(x) for x in zip(*depth, strict=True))
    if len(depth_geoms) == 0:
        raise InputError(f"{path}: the depth area layers {depth_names} hold no polygons")
    if hazards:
        hazard_geoms, valsou, hazard_layers = (np.concatenate(x) for x in zip(*hazards, strict=True))
    else:
        hazard_geoms, valsou, hazard_layers = _empty()
    return depth_geoms, drval1, depth_layers, land[0], hazard_geoms, valsou, hazard_layers


class _LayerReader:
    """Reads layers of one file into (geometries, attribute values, layer names) in lon/lat."""

    def __init__(self, path: Path, open_options: dict[str, str], repair: bool) -> None:
        self.path, self.open_options, self.repair = path, open_options, repair

    def read(
        self, layer: str, attribute: str | None, polygons_only: bool = False
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        try:  # one open per layer: reading all fields is cheaper than asking for them first
            meta, _, wkb, values = raw.read(self.path, layer=layer, **self.open_options)
        except (DataSourceError, DataLayerError) as error:
            raise InputError(f"{self.path}: cannot read layer {layer} ({_first_line(error)})") from error
        fields = list(meta["fields"])
        if attribute is not None and attribute not in fields:
            if polygons_only:
                raise InputError(
                    f"{self.path}: layer {layer} has no depth attribute {attribute!r} "
                    f"(fields: {', '.join(fields)})"
                )
            attribute = None  # a hazard without VALSOU: its depth is unknown
        try:  # GEOS refuses some rings outright (unclosed, fewer than 4 points)
            geometries = shapely.from_wkb(wkb) if wkb is not None else np.array([], dtype=object)
        except shapely.errors.GEOSException as error:
            raise InputError(f"{self.path}: layer {layer} has a malformed geometry ({error})") from error
        value = np.full(len(geometries), np.nan)
        if attribute is not None:
            try:  # nulls arrive as None in object columns: unknown depth
                column = values[fields.index(attribute)]
                value = np.array(
                    [np.nan if v is None else v for v in column] if column.dtype == object else column,
                    dtype=float,
                )
            except (TypeError, ValueError) as error:
                raise InputError(
                    f"{self.path}: layer {layer} attribute {attribute} is not numeric ({error})"
                ) from error
        present = ~shapely.is_missing(geometries) & ~shapely.is_empty(geometries)
        geometries = self._valid(self._to_wgs84(geometries[present], meta.get("crs")), layer)
        geometries, index = shapely.get_parts(geometries, return_index=True)
        value = value[present][index]
        if polygons_only:
            polygon = shapely.get_type_id(geometries) == shapely.GeometryType.POLYGON
            geometries, value = geometries[polygon], value[polygon]
        return geometries, value, np.full(len(geometries), layer, dtype=object)

    def _to_wgs84(self, geometries: np.ndarray, crs: str | None) -> np.ndarray:
        if crs is None or CRS.from_user_input(crs).equals(CRS.from_epsg(4326), ignore_axis_order=True):
            return geometries
        transformer = Transformer.from_crs(crs, "EPSG:4326", always_xy=True)
        return shapely.transform(
            geometries, lambda xy: np.column_stack(transformer.transform(xy[:, 0], xy[:, 1]))
        )

    def _valid(self, geometries: np.ndarray, layer: str) -> np.ndarray:
        invalid = np.flatnonzero(~shapely.is_valid(geometries))
        if len(invalid) == 0:
            return geometries
        if self.repair:  # polygons assembled by the S-57 driver from the cell's own edges
            geometries = geometries.copy()
            geometries[invalid] = shapely.make_valid(geometries[invalid])
            return geometries
        reason = shapely.is_valid_reason(geometries[invalid[0]])
        raise InputError(
            f"{self.path}: layer {layer} has {len(invalid)} invalid geometries; "
            f"feature {int(invalid[0])}: {reason}"
        )


def _empty() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.array([], dtype=object), np.array([], dtype=float), np.array([], dtype=object)


def _first_line(error: Exception) -> str:
    return str(error).splitlines()[0] if str(error) else type(error).__name__
