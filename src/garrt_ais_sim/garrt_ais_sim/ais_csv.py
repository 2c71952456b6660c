"""AIS position CSV files -> columnar records: the Danish Maritime Authority and US MarineCadastre formats.

Both formats carry the vessel's static columns (draught, length, ship type) on each row; rows that
know them also become static reports, so the join fills the vessel's other rows. Rows with the
wrong number of fields or without a valid MMSI are counted as garbled and skipped; rows whose
position is empty or not a number count as no_position; other fields that are not numbers are unknown.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.csv as pacsv

from garrt_ais_sim.ais_records import (
    KNOT_M_S,
    NAV_STATUS_UNDEFINED,
    AisFileData,
    AisRecords,
    ReadSummary,
    StaticReports,
)
from garrt_enc.errors import InputError

DMA_HEADER_START = "# Timestamp"
MARINECADASTRE_HEADER_START = "MMSI,BaseDateTime"

# DMA writes ship types and navigational status as text; ITU-R M.1371-5 codes for them
# (ship type: first code of the group, e.g. 70 "cargo, all ships of this type").
_DMA_SHIP_TYPES = {
    "wig": 20, "fishing": 30, "towing": 31, "towing long/wide": 32, "dredging": 33, "diving": 34,
    "military": 35, "sailing": 36, "pleasure": 37, "hsc": 40, "pilot": 50, "sar": 51, "tug": 52,
    "port tender": 53, "anti-pollution": 54, "law enforcement": 55, "medical": 58,
    "not party to conflict": 59, "passenger": 60, "cargo": 70, "tanker": 80, "other": 90,
}  # fmt: skip
_DMA_NAV_STATUS = {
    "under way using engine": 0, "at anchor": 1, "not under command": 2,
    "restricted maneuverability": 3, "constrained by her draught": 4, "moored": 5, "aground": 6,
    "engaged in fishing": 7, "under way sailing": 8, "ais-sart": 14, "unknown value": 15,
}  # fmt: skip
_DMA_VESSEL_MOBILES = ("class a", "class b")  # "Type of mobile" rows that are vessel positions

_HEADING_NA_DEG = 511.0
_SOG_NA_KN = 102.3
_COG_NA_DEG = 360.0


@dataclass(frozen=True)
class _CsvFormat:
    name: str
    time: str
    time_format: str
    mmsi: str
    lat: str
    lon: str
    sog_kn: str
    cog_deg: str
    heading_deg: str
    draught: str
    length: str
    ship_type: str
    nav_status: str


DMA_FORMAT = _CsvFormat(
    "DMA CSV", "# Timestamp", "%d/%m/%Y %H:%M:%S", "MMSI", "Latitude", "Longitude", "SOG", "COG",
    "Heading", "Draught", "Length", "Ship type", "Navigational status",
)  # fmt: skip
MARINECADASTRE_FORMAT = _CsvFormat(
    "MarineCadastre CSV", "BaseDateTime", "%Y-%m-%dT%H:%M:%S", "MMSI", "LAT", "LON", "SOG", "COG",
    "Heading", "Draft", "Length", "VesselType", "Status",
)  # fmt: skip


def csv_format_of(first_line: str) -> _CsvFormat | None:
    """The CSV format a header line announces, or None."""
    if first_line.startswith(DMA_HEADER_START):
        return DMA_FORMAT
    if first_line.startswith(MARINECADASTRE_HEADER_START):
        return MARINECADASTRE_FORMAT
    return None


def _floats(table: pa.Table, name: str) -> np.ndarray:
    """A column as float64, NaN where empty or not a number."""
    column = table.column(name)
    if pa.types.is_floating(column.type) or pa.types.is_integer(column.type):
        return column.to_numpy(zero_copy_only=False).astype(np.float64)
    text = column.to_pylist()
    out = np.full(len(text), np.nan)
    for i, value in enumerate(text):
        try:
            out[i] = float(value)
        except (TypeError, ValueError):
            pass
    return out


def _codes(table: pa.Table, name: str, names: dict[str, int], unknown: int) -> np.ndarray:
    """Integer codes of a column that holds either numbers or the DMA's text names."""
    column = table.column(name)
    if pa.types.is_integer(column.type) or pa.types.is_floating(column.type):
        values = column.to_numpy(zero_copy_only=False).astype(np.float64)
        return np.where(np.isfinite(values), values, unknown).astype(np.int64)
    lowered = pc.utf8_lower(pc.utf8_trim_whitespace(column.cast(pa.string()))).to_pylist()
    return np.array([names.get(v, unknown) if v is not None else unknown for v in lowered], np.int64)


def _epoch_seconds(table: pa.Table, fmt: _CsvFormat) -> np.ndarray:
    """POSIX seconds of the time column (both formats write UTC without a zone), NaN when unparsable."""
    column = table.column(fmt.time)
    if not pa.types.is_timestamp(column.type):
        column = pc.strptime(column.cast(pa.string()), format=fmt.time_format, unit="ms", error_is_null=True)
    millis = column.cast(pa.timestamp("ms")).cast(pa.int64()).to_numpy(zero_copy_only=False)
    return np.where(pc.is_null(column).to_numpy(zero_copy_only=False), np.nan, millis / 1000.0)


def _read_table(path: Path, fmt: _CsvFormat, summary: ReadSummary) -> pa.Table:
    def skip_bad_row(row) -> str:
        summary.garbled += 1
        return "skip"

    wanted = [fmt.time, fmt.mmsi, fmt.lat, fmt.lon, fmt.sog_kn, fmt.cog_deg, fmt.heading_deg]
    wanted += [fmt.draught, fmt.length, fmt.ship_type, fmt.nav_status]
    if fmt is DMA_FORMAT:
        wanted.append("Type of mobile")
    with open(path, encoding="utf-8", errors="replace") as stream:
        header = [name.strip() for name in stream.readline().rstrip("\r\n").split(",")]
    missing = [name for name in wanted if name not in header]
    if missing:
        raise InputError(f"{path}: {fmt.name} header lacks the columns {missing}")
    convert = pacsv.ConvertOptions(
        include_columns=wanted,
        timestamp_parsers=[fmt.time_format],
        strings_can_be_null=True,
        column_types={fmt.mmsi: pa.string()},
    )
    parse = pacsv.ParseOptions(invalid_row_handler=skip_bad_row)
    try:
        return pacsv.read_csv(path, parse_options=parse, convert_options=convert)
    except pa.ArrowInvalid:
        # a value of the wrong type somewhere: read text and convert column by column, tolerantly
        text_types = {name: pa.string() for name in wanted}
        convert = pacsv.ConvertOptions(
            include_columns=wanted, column_types=text_types, strings_can_be_null=True
        )
        return pacsv.read_csv(path, parse_options=parse, convert_options=convert)


def read_position_csv(path: str | Path) -> AisFileData:
    """A DMA or MarineCadastre CSV file: positions, the static columns as reports, a summary."""
    path = Path(path)
    with open(path, encoding="utf-8", errors="replace") as stream:
        fmt = csv_format_of(stream.readline())
    if fmt is None:
        raise InputError(
            f"{path}: unknown CSV header (expected '{DMA_HEADER_START},...' or 'MMSI,BaseDateTime,...')"
        )
    summary = ReadSummary(files=[str(path)])
    table = _read_table(path, fmt, summary)
    n = table.num_rows
    mmsi = _floats(table, fmt.mmsi)
    lat, lon = _floats(table, fmt.lat), _floats(table, fmt.lon)
    t = _epoch_seconds(table, fmt)
    valid_mmsi = np.isfinite(mmsi) & (mmsi > 0) & (mmsi < 2**32)
    summary.garbled += int(np.count_nonzero(~valid_mmsi))
    keep = valid_mmsi
    if fmt is DMA_FORMAT:
        mobile = pc.utf8_lower(table.column("Type of mobile").cast(pa.string())).to_pylist()
        vessel = np.array([m in _DMA_VESSEL_MOBILES for m in mobile], bool) if n else np.zeros(0, bool)
        summary.other_messages += int(np.count_nonzero(keep & ~vessel))
        keep = keep & vessel
    has_position = (np.abs(lat) <= 90.0) & (np.abs(lon) <= 180.0)
    summary.no_position += int(np.count_nonzero(keep & ~has_position))
    summary.messages += int(np.count_nonzero(valid_mmsi))
    keep &= has_position

    sog_kn, cog_deg = _floats(table, fmt.sog_kn), _floats(table, fmt.cog_deg)
    heading_deg = _floats(table, fmt.heading_deg)
    draught, length = _floats(table, fmt.draught), _floats(table, fmt.length)
    draught[~(draught > 0)] = np.nan  # 0 = not available (ITU-R M.1371 and both CSV exports)
    length[~(length > 0)] = np.nan
    ship_type = _codes(table, fmt.ship_type, _DMA_SHIP_TYPES, 0)
    nav_status = _codes(table, fmt.nav_status, _DMA_NAV_STATUS, NAV_STATUS_UNDEFINED)
    ship_type = np.where((ship_type >= 0) & (ship_type < 2**16), ship_type, 0)
    nav_status = np.where((nav_status >= 0) & (nav_status <= 15), nav_status, NAV_STATUS_UNDEFINED)

    deg = math.pi / 180.0
    sog = np.where((sog_kn >= 0) & (sog_kn < _SOG_NA_KN), sog_kn * KNOT_M_S, np.nan)
    cog = np.where((cog_deg >= 0) & (cog_deg < _COG_NA_DEG), cog_deg * deg, np.nan)
    heading = np.where((heading_deg >= 0) & (heading_deg < 360.0), heading_deg * deg, np.nan)
    columns = dict(
        mmsi=mmsi, t=t, sog=sog, cog=cog, heading=heading, draught=draught, length=length,
        lat=lat, lon=lon, ship_type=ship_type, nav_status=nav_status,
    )  # fmt: skip
    positions = AisRecords(**{name: value[keep] for name, value in columns.items()})
    summary.positions = len(positions)
    known = (np.isfinite(draught) | np.isfinite(length) | (ship_type > 0)) & valid_mmsi
    static = StaticReports(mmsi[known], t[known], draught[known], length[known], ship_type[known])
    summary.static_reports = len(static)
    return AisFileData(positions, static, summary)
