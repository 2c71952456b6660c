"""Chart cells made for tests from the real cell US4MD81M, read and written with pyogrio directly.

`read_layers` reads a cell's layers without garrt_enc's reader (the independent side of the tests);
`write_cell` writes a GeoPackage cell with S-57 layer names, its coverage (M_COVR) and a DSID table
giving its compilation scale and usage band, the form in which GARRT reads the rank of a
GeoPackage; `cut_cell` keeps the part of a cell's layers inside a region.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import shapely
from pyogrio import raw

S57_OPTIONS = {"UPDATES": "APPLY", "SPLIT_MULTIPOINT": "ON", "RETURN_PRIMITIVES": "OFF"}
LAYERS = {  # layer -> its value field (None: geometry only)
    "DEPARE": "DRVAL1",
    "DRGARE": "DRVAL1",
    "LNDARE": None,
    "OBSTRN": "VALSOU",
    "WRECKS": "VALSOU",
    "UWTROC": "VALSOU",
    "M_COVR": "CATCOV",
}


def read_layers(path: Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """layer -> (geometries as single parts, values) straight from GDAL."""
    layers = {}
    for name, field in LAYERS.items():
        meta, _, wkb, values = raw.read(path, layer=name, **S57_OPTIONS)
        geometries = shapely.from_wkb(wkb)
        value = (
            np.array([np.nan if v is None else v for v in values[list(meta["fields"]).index(field)]], float)
            if field
            else np.full(len(geometries), np.nan)
        )
        geometries = shapely.make_valid(geometries)
        parts, index = shapely.get_parts(geometries, return_index=True)
        layers[name] = (parts, value[index])
    return layers


def cut_cell(layers: dict, region: shapely.Geometry) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The parts of every layer inside the region (coverage: the cell's coverage there)."""
    cut = {}
    for name, (geometries, values) in layers.items():
        clipped = shapely.intersection(geometries, region)
        parts, index = shapely.get_parts(clipped, return_index=True)
        same = shapely.get_dimensions(parts) == shapely.get_dimensions(geometries[index])
        keep = same & ~shapely.is_empty(parts)
        cut[name] = (parts[keep], values[index][keep])
    return cut


def write_cell(path: Path, layers: dict[str, tuple[np.ndarray, np.ndarray]], dsid: dict[str, object]) -> Path:
    """A GeoPackage cell: the layers (M_COVR among them) and a DSID table without geometry."""
    for k, (name, (geometries, values)) in enumerate(layers.items()):
        field = LAYERS[name]
        raw.write(
            path,
            shapely.to_wkb(geometries),
            [values] if field else [],
            [field] if field else [],
            layer=name,
            driver="GPKG",
            geometry_type="Unknown",
            crs="EPSG:4326",
            append=k > 0,
        )
    raw.write(
        path,
        None,
        [np.array([value], dtype=object if isinstance(value, str) else np.int32) for value in dsid.values()],
        list(dsid),
        layer="DSID",
        driver="GPKG",
        append=True,
    )
    return path


def dsid(name: str, scale: int, band: int, sounding_datum: int = 12) -> dict[str, object]:
    """A DSID table row as GDAL reads it from an S-57 cell: name, scale, usage band, datums."""
    return {
        "DSID_DSNM": name,
        "DSPM_CSCL": scale,
        "DSID_INTU": band,
        "DSPM_SDAT": sounding_datum,
        "DSPM_HDAT": 2,
    }
