"""Columnar AIS records <-> Parquet (one column per AisRecords field, SI units, schema-tagged)."""

from __future__ import annotations

from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from garrt_ais_sim.ais_records import AisFileData, AisRecords, ReadSummary, file_data_from_records
from garrt_enc.errors import InputError

SCHEMA_TAG = b"garrt.ais_records"
SCHEMA_VERSION = b"1"


def write_parquet(records: AisRecords, path: str | Path) -> None:
    """Write records to a Parquet file (columns named as the AisRecords fields)."""
    table = pa.table(records.columns())
    table = table.replace_schema_metadata({SCHEMA_TAG: SCHEMA_VERSION})
    pq.write_table(table, path)


def read_parquet(path: str | Path) -> AisFileData:
    """A Parquet file of AisRecords columns; rows that know draught/length/type also count as static reports."""
    path = Path(path)
    try:
        table = pq.read_table(path)
    except (pa.ArrowInvalid, OSError) as error:
        raise InputError(f"{path}: not a readable Parquet file: {error}") from error
    metadata = table.schema.metadata or {}
    if metadata.get(SCHEMA_TAG) != SCHEMA_VERSION:
        raise InputError(f"{path}: Parquet file without the {SCHEMA_TAG.decode()} v1 schema tag")
    missing = [name for name in AisRecords.empty().columns() if name not in table.column_names]
    if missing:
        raise InputError(f"{path}: Parquet AIS records lack the columns {missing}")
    records = AisRecords(**{name: table.column(name).to_numpy() for name in AisRecords.empty().columns()})
    summary = ReadSummary(messages=len(records), positions=len(records), files=[str(path)])
    return file_data_from_records(records, summary)
