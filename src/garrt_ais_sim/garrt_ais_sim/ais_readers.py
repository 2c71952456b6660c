"""`read_ais(paths)`: any supported AIS history -> one columnar record set with static data joined.

Formats, recognised by content (and the extension for bags): raw NMEA (plain or gzip), DMA CSV,
MarineCadastre CSV, Parquet of AisRecords, and rosbag2 bags of AisReport (`.mcap` or a bag
directory), read by garrt_ais_sim.bag_io.read_ais_bag.
"""

from __future__ import annotations

import gzip
import importlib
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from garrt_ais_sim.ais_csv import csv_format_of, read_position_csv
from garrt_ais_sim.ais_nmea import read_nmea
from garrt_ais_sim.ais_parquet import read_parquet
from garrt_ais_sim.ais_records import (
    AisFileData,
    AisRecords,
    ReadSummary,
    StaticReports,
    file_data_from_records,
    join_static,
)
from garrt_enc.errors import InputError

_NMEA_STARTS = (b"!", b"\\", b"$")


def _first_line(path: Path) -> bytes:
    with open(path, "rb") as probe:
        head = probe.read(2)
    opener = gzip.open if head == b"\x1f\x8b" else open
    try:
        with opener(path, "rb") as stream:
            for line in stream:
                if line.strip():
                    return line.strip()
    except (OSError, EOFError) as error:
        raise InputError(f"{path}: cannot read: {error}") from error
    return b""


def ais_format_of(path: str | Path) -> str:
    """'nmea', 'csv', 'parquet' or 'bag' for a path; InputError when it is none of them."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: no such AIS file or bag")
    if path.is_dir():
        if (path / "metadata.yaml").exists() or any(path.glob("*.mcap")) or any(path.glob("*.db3")):
            return "bag"
        raise InputError(f"{path}: a directory that is not a rosbag2 bag (no metadata.yaml or .mcap)")
    if path.suffix in (".mcap", ".db3"):
        return "bag"
    with open(path, "rb") as probe:
        if probe.read(4) == b"PAR1":
            return "parquet"
    first = _first_line(path)
    if first.startswith(_NMEA_STARTS):
        return "nmea"
    if csv_format_of(first.decode("utf-8", "replace")) is not None:
        return "csv"
    raise InputError(f"{path}: not a recognised AIS format (NMEA, DMA/MarineCadastre CSV, Parquet, rosbag2)")


def _read_bag(path: Path) -> AisFileData:
    """A bag through garrt_ais_sim.bag_io.read_ais_bag, imported only when a bag is read.

    read_ais_bag(path) returns AisFileData or (AisRecords, ReadSummary); AisReport rows carry
    their static columns, so they double as static reports.
    """
    try:
        bag_io = importlib.import_module("garrt_ais_sim.bag_io")
        read_ais_bag = bag_io.read_ais_bag
    except (ImportError, AttributeError) as error:
        raise InputError(
            f"{path}: reading AIS bags needs garrt_ais_sim.bag_io.read_ais_bag, not available here"
        ) from error
    result = read_ais_bag(path)
    if isinstance(result, AisFileData):
        return result
    records, summary = result
    return file_data_from_records(records, summary)


_READERS = {"nmea": read_nmea, "csv": read_position_csv, "parquet": read_parquet, "bag": _read_bag}


def read_ais_file(path: str | Path) -> AisFileData:
    """One file's positions, static reports and summary, static data not yet joined."""
    return _READERS[ais_format_of(path)](Path(path))


def join_files(parts: list[AisFileData]) -> tuple[AisRecords, ReadSummary]:
    """Concatenate files and join every vessel's latest static data over all of them."""
    records = AisRecords.concatenate([p.positions for p in parts])
    static = StaticReports.concatenate([p.static for p in parts])
    summary = ReadSummary()
    for part in parts:
        summary = summary.merge(part.summary)
    summary.vessels = int(np.unique(records.mmsi).size)
    return join_static(records, static), summary


def read_ais(paths: Iterable[str | Path]) -> tuple[AisRecords, ReadSummary]:
    """Read AIS history files of any supported format into one record set and a summary.

    Every position gets its vessel's latest known draught, length and ship type from the static
    reports in all the files (see `join_static` for why also earlier positions get it).
    """
    paths = list(paths)
    if not paths:
        raise InputError("no AIS input files given")
    return join_files([read_ais_file(p) for p in paths])
