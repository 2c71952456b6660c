"""Columnar AIS data: position reports, the vessels' static reports and a read summary.

A row of `AisRecords` is the paper's message m_i = (MMSI, t, SOG, D, lat, lon) plus COG, heading,
length, ship type and navigational status. Columns are numpy arrays in SI units (s, m/s, rad, m);
latitude and longitude stay in degrees WGS84. Unknown values are NaN (floats), 0 (ship type) or
15 (navigational status, "not defined").
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

KNOT_M_S = 1852.0 / 3600.0  # one knot in m/s (international nautical mile, 1852 m)
NAV_STATUS_UNDEFINED = 15  # ITU-R M.1371-5, navigational status 15 = not defined

_DTYPES: dict[str, type] = {
    "mmsi": np.uint32,
    "t": np.float64,
    "sog": np.float64,
    "cog": np.float64,
    "heading": np.float64,
    "draught": np.float64,
    "length": np.float64,
    "lat": np.float64,
    "lon": np.float64,
    "ship_type": np.uint16,
    "nav_status": np.uint8,
}


@dataclass
class AisRecords:
    """AIS position reports as columns of equal length.

    t is POSIX seconds UTC (NaN when the source gives no time); sog m/s; cog and heading rad clockwise
    from north; draught and length m (NaN unknown); lat, lon degrees.
    """

    mmsi: np.ndarray
    t: np.ndarray
    sog: np.ndarray
    cog: np.ndarray
    heading: np.ndarray
    draught: np.ndarray
    length: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    ship_type: np.ndarray
    nav_status: np.ndarray

    def __post_init__(self) -> None:
        for name, dtype in _DTYPES.items():
            setattr(self, name, np.ascontiguousarray(getattr(self, name), dtype=dtype))
        sizes = {name: getattr(self, name).shape for name in _DTYPES}
        if len(set(sizes.values())) != 1 or len(next(iter(sizes.values()))) != 1:
            raise ValueError(f"AisRecords columns must be 1-D of equal length, got {sizes}")

    @classmethod
    def empty(cls) -> AisRecords:
        return cls(**{name: np.empty(0, dtype) for name, dtype in _DTYPES.items()})

    @classmethod
    def from_columns(cls, n: int, **columns: np.ndarray) -> AisRecords:
        """Records of length n from the given columns; absent ones are filled with 'unknown'."""
        unknown = {"ship_type": 0, "nav_status": NAV_STATUS_UNDEFINED}
        full = {}
        for name, dtype in _DTYPES.items():
            if name in columns:
                full[name] = columns[name]
            else:
                full[name] = np.full(n, unknown.get(name, np.nan), dtype)
        return cls(**full)

    @classmethod
    def concatenate(cls, parts: list[AisRecords]) -> AisRecords:
        if not parts:
            return cls.empty()
        return cls(**{name: np.concatenate([getattr(p, name) for p in parts]) for name in _DTYPES})

    def __len__(self) -> int:
        return len(self.mmsi)

    def select(self, index: np.ndarray) -> AisRecords:
        """The rows picked by a boolean mask or an index array."""
        return AisRecords(**{name: getattr(self, name)[index] for name in _DTYPES})

    def columns(self) -> dict[str, np.ndarray]:
        return {name: getattr(self, name) for name in _DTYPES}

    @property
    def vessel_count(self) -> int:
        return int(np.unique(self.mmsi).size)


@dataclass
class StaticReports:
    """Static and voyage data (type 5, type 24, CSV columns): one row per report, NaN/0 unknown."""

    mmsi: np.ndarray
    t: np.ndarray
    draught: np.ndarray
    length: np.ndarray
    ship_type: np.ndarray

    def __post_init__(self) -> None:
        for name in ("mmsi", "t", "draught", "length", "ship_type"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name), dtype=_DTYPES[name]))

    @classmethod
    def empty(cls) -> StaticReports:
        return cls(*(np.empty(0, _DTYPES[n]) for n in ("mmsi", "t", "draught", "length", "ship_type")))

    @classmethod
    def concatenate(cls, parts: list[StaticReports]) -> StaticReports:
        if not parts:
            return cls.empty()
        return cls(
            *(
                np.concatenate([getattr(p, n) for p in parts])
                for n in ("mmsi", "t", "draught", "length", "ship_type")
            )
        )

    def __len__(self) -> int:
        return len(self.mmsi)

    def latest_per_vessel(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """For each field, (mmsi, value) of the latest report per vessel that knows the field.

        Reports without a time count as older than any timed one; among equal times the later
        row in the input wins.
        """
        t = np.where(np.isnan(self.t), -np.inf, self.t)
        order = np.lexsort((np.arange(len(self)), t, self.mmsi))  # by mmsi, then time, then row
        latest = {}
        for name in ("draught", "length", "ship_type"):
            values = getattr(self, name)[order]
            mmsi = self.mmsi[order]
            known = ~np.isnan(values) if values.dtype.kind == "f" else values != 0
            mmsi, values = mmsi[known], values[known]
            last = np.r_[mmsi[1:] != mmsi[:-1], True] if len(mmsi) else np.zeros(0, bool)
            latest[name] = (mmsi[last], values[last])
        return latest


def join_static(records: AisRecords, static: StaticReports) -> AisRecords:
    """Fill each position's unknown draught, length and ship type from its vessel's static data.

    History policy: the latest static report of the vessel anywhere in the inputs applies to all of
    its positions, also those sent before that report (a vessel's draught rarely changes within a
    file, and the first minutes of a file would otherwise lose every vessel whose type 5 comes
    later; type 5 is sent only every 6 minutes). A value the position row carries itself (CSV
    formats) is kept.
    """
    filled = {}
    for name, (mmsi, values) in static.latest_per_vessel().items():
        column = getattr(records, name).copy()  # never write into the caller's arrays
        if len(mmsi):
            unknown = np.isnan(column) if column.dtype.kind == "f" else column == 0
            pos = np.minimum(np.searchsorted(mmsi, records.mmsi), len(mmsi) - 1)
            found = unknown & (mmsi[pos] == records.mmsi)
            column[found] = values[pos[found]]
        filled[name] = column
    return AisRecords(**{**records.columns(), **filled})


@dataclass
class ReadSummary:
    """What a reader saw: counts of messages, position and static reports, skipped lines."""

    messages: int = 0  # decoded AIS messages (a multi-sentence message counts once)
    positions: int = 0  # vessel position reports kept (types 1, 2, 3, 18, 19, 27 or CSV rows)
    static_reports: int = 0  # type 5 / type 24 reports (or CSV rows with static columns)
    garbled: int = 0  # lines or messages that could not be parsed, counted and skipped
    no_position: int = 0  # position reports without a valid position (lat 91 / lon 181 "not available")
    other_messages: int = 0  # decoded messages of other types (base stations, aids to navigation, ...)
    other_sentences: int = 0  # well-formed non-AIS sentences ($PSTT, $PFEC, ...), ignored
    incomplete: int = 0  # multi-sentence messages whose fragments never all arrived
    message_types: dict[int, int] = field(default_factory=dict)  # AIS message type -> count
    files: list[str] = field(default_factory=list)
    vessels: int = 0  # distinct MMSI among the kept positions (set once the files are joined)

    def merge(self, other: ReadSummary) -> ReadSummary:
        """The summary of both reads (vessels is not additive: it is recomputed by the caller)."""
        merged = ReadSummary()
        for f in fields(ReadSummary):
            mine, theirs = getattr(self, f.name), getattr(other, f.name)
            if isinstance(mine, dict):
                setattr(
                    merged, f.name, {k: mine.get(k, 0) + theirs.get(k, 0) for k in sorted({*mine, *theirs})}
                )
            else:
                setattr(merged, f.name, mine + theirs)
        merged.vessels = 0
        return merged

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(ReadSummary)}


@dataclass
class AisFileData:
    """One file's content: positions (own static columns only), its static reports, its summary."""

    positions: AisRecords
    static: StaticReports
    summary: ReadSummary


def file_data_from_records(records: AisRecords, summary: ReadSummary) -> AisFileData:
    """File data for records that carry their static columns (Parquet, bags): rows that know
    draught, length or ship type double as the vessel's static reports."""
    known = np.isfinite(records.draught) | np.isfinite(records.length) | (records.ship_type > 0)
    static = StaticReports(
        records.mmsi[known],
        records.t[known],
        records.draught[known],
        records.length[known],
        records.ship_type[known],
    )
    summary.static_reports = max(summary.static_reports, len(static))
    return AisFileData(records, static, summary)
