"""Writing S-57 exchange-set catalogues (CATALOG.031, ISO/IEC 8211) for tests.

The layout follows S-57 Part 3 (7.6, catalogue directory record: CATD field); GDAL's S-57 driver
reads these catalogues itself, which the tests use as the independent reader.
"""

from __future__ import annotations

from pathlib import Path

FT, UT = b"\x1e", b"\x1f"
CATD_LABELS = b"RCNM!RCID!FILE!LFIL!VOLM!IMPL!SLAT!WLON!NLAT!ELON!CRCS!COMT"
CATD_FORMAT = b"(A(2),I(10),3A,A(3),4R,2A)"


def _record(leader_id: bytes, field_control: bytes, fields: list[tuple[bytes, bytes]]) -> bytes:
    size_length, size_position, size_tag = 4, 5, 4
    directory, area = b"", b""
    for tag, body in fields:
        directory += tag + b"%04d" % len(body) + b"%05d" % len(area)
        area += body
    directory += FT
    base = 24 + len(directory)
    length = base + len(area)
    leader = (
        b"%05d" % length
        + b"3"
        + leader_id
        + b"E1 "
        + field_control
        + b"%05d" % base
        + (b" ! " if leader_id == b"L" else b"   ")
        + b"%d%d0%d" % (size_length, size_position, size_tag)
    )
    assert len(leader) == 24
    return leader + directory + area


def write_catalogue(path: Path, files: list[str]) -> Path:
    """A CATALOG.031 listing `files` (paths below the catalogue, backslash-separated)."""
    ddr = _record(
        b"L",
        b"09",
        [
            (b"0000", b"0000;&   " + b"CATALOG" + FT),
            (b"0001", b"0100;&   ISO 8211 Record Identifier" + UT + UT + b"(I(5))" + FT),
            (b"CATD", b"1600;&   Catalogue Directory field" + UT + CATD_LABELS + UT + CATD_FORMAT + FT),
        ],
    )
    records = [ddr]
    for k, name in enumerate(["CATALOG.031", *files], start=1):
        impl = b"ASC" if name.upper() == "CATALOG.031" else b"BIN"
        catd = (
            b"CD"
            + b"%010d" % k
            + name.encode()
            + UT
            + UT
            + b"V01X01"
            + UT
            + impl
            + b"38.3"
            + UT
            + b"-76.7"
            + UT
            + b"39.1"
            + UT
            + b"-75.9"
            + UT
            + UT
            + UT
            + FT
        )
        records.append(_record(b"D", b"  ", [(b"0001", b"%05d" % k + FT), (b"CATD", catd)]))
    path.write_bytes(b"".join(records))
    return path
