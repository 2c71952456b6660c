"""Raw AIS NMEA (!AIVDM / !AIVDO / !BSVDM ...) -> columnar records, decoded with pyais.

Understands multi-sentence messages, NMEA 4.10 tag blocks (`\\c:<unix time>,...*hh\\`, on the
sentence's line or on a line of their own) and the Danish Maritime Authority's `$PGHP` timestamp
sentences, or a POSIX time appended after the checksum (`...*hh,1411920140`). A timestamp applies to the next AIS sentence; a message takes the time of its first
timed fragment. Plain or gzip files. Garbled lines (bad checksum, unknown sentence, undecodable
payload) are counted in the summary and skipped, never fatal.
"""

from __future__ import annotations

import calendar
import gzip
import math
from collections.abc import Iterable, Iterator
from pathlib import Path

from pyais.messages import AISSentence

from garrt_ais_sim.ais_records import (
    KNOT_M_S,
    NAV_STATUS_UNDEFINED,
    AisFileData,
    AisRecords,
    ReadSummary,
    StaticReports,
)

POSITION_TYPES = frozenset({1, 2, 3, 18, 19, 27})  # ITU-R M.1371 vessel position reports
STATIC_TYPES = frozenset({5, 24})  # static and voyage related data, static data report (class B)

# ITU-R M.1371-5 "not available" codes, as pyais converts them
_SOG_NA_KN = 102.3
_SOG_NA_KN_TYPE27 = 63
_COG_NA_DEG = 360.0
_COG_NA_DEG_TYPE27 = 511
_HEADING_NA = 511
_LAT_NA = 91.0
_LON_NA = 181.0

_DEG = math.pi / 180.0
_NAN = math.nan


def open_text_lines(path: Path) -> Iterator[bytes]:
    """Lines of a plain or gzip-compressed file, as bytes."""
    with open(path, "rb") as probe:
        gzipped = probe.read(2) == b"\x1f\x8b"
    opener = gzip.open if gzipped else open
    with opener(path, "rb") as stream:
        yield from stream


def tag_block_prefix(t: float) -> str:
    """An NMEA 4.10 tag block carrying the receiver time `c:` (whole POSIX seconds) and its checksum."""
    body = f"c:{int(t)}"
    checksum = 0
    for char in body.encode():
        checksum ^= char
    return f"\\{body}*{checksum:02X}\\"


def _tag_block_time(tag: bytes) -> float | None:
    """POSIX seconds from a tag block's `c:` field (seconds, or milliseconds in some feeds)."""
    body = tag.split(b"*", 1)[0]
    for item in body.split(b","):
        if item.startswith(b"c:"):
            value = float(item[2:])
            return value / 1000.0 if value > 1e11 else value
    return None


def _pghp_time(sentence: bytes) -> float:
    """POSIX seconds from `$PGHP,1,yyyy,mm,dd,HH,MM,SS,mmm,...` (DMA/Gatehouse)."""
    f = sentence.split(b",")
    year, month, day, hour, minute, second, milli = (int(x) for x in f[2:9])
    if not (1 <= month <= 12 and 1 <= day <= 31 and hour < 24 and minute < 60 and second < 61):
        raise ValueError("timestamp out of range")
    return calendar.timegm((year, month, day, hour, minute, second)) + milli / 1000.0


class _Columns:
    """Python lists that become the numpy columns (appending to lists is the fast way)."""

    def __init__(self) -> None:
        self.pos = {k: [] for k in ("mmsi", "t", "sog", "cog", "heading", "lat", "lon", "nav_status")}
        self.static = {k: [] for k in ("mmsi", "t", "draught", "length", "ship_type")}

    def add_static(self, mmsi: int, t: float, draught: float, length: float, ship_type: int) -> None:
        s = self.static
        s["mmsi"].append(mmsi)
        s["t"].append(t)
        s["draught"].append(draught)
        s["length"].append(length)
        s["ship_type"].append(ship_type)


def _length(to_bow: int, to_stern: int) -> float:
    total = (to_bow or 0) + (to_stern or 0)
    return float(total) if total > 0 else _NAN


def _add_message(msg, t: float, cols: _Columns, summary: ReadSummary) -> None:
    """File one decoded pyais message into the columns."""
    kind = msg.msg_type
    summary.messages += 1
    summary.message_types[kind] = summary.message_types.get(kind, 0) + 1
    if kind in POSITION_TYPES:
        lat, lon = msg.lat, msg.lon
        if (
            lat is None
            or lon is None
            or abs(lat) > 90.0
            or abs(lon) > 180.0
            or lat == _LAT_NA
            or lon == _LON_NA
        ):
            summary.no_position += 1
            return
        speed, course, heading = msg.speed, msg.course, getattr(msg, "heading", _HEADING_NA)
        if kind == 27:
            sog = _NAN if speed == _SOG_NA_KN_TYPE27 else speed * KNOT_M_S
            cog = _NAN if course == _COG_NA_DEG_TYPE27 else course * _DEG
        else:
            sog = _NAN if speed is None or speed >= _SOG_NA_KN else speed * KNOT_M_S
            cog = _NAN if course is None or course >= _COG_NA_DEG else course * _DEG
        p = cols.pos
        p["mmsi"].append(msg.mmsi)
        p["t"].append(t)
        p["sog"].append(sog)
        p["cog"].append(cog)
        p["heading"].append(_NAN if heading is None or heading >= 360 else heading * _DEG)
        p["lat"].append(lat)
        p["lon"].append(lon)
        status = getattr(msg, "status", None)
        p["nav_status"].append(NAV_STATUS_UNDEFINED if status is None else int(status))
        summary.positions += 1
        if kind == 19:
            cols.add_static(msg.mmsi, t, _NAN, _length(msg.to_bow, msg.to_stern), int(msg.ship_type or 0))
    elif kind == 5:
        draught = msg.draught or 0.0
        cols.add_static(
            msg.mmsi,
            t,
            draught if draught > 0 else _NAN,
            _length(msg.to_bow, msg.to_stern),
            int(msg.ship_type or 0),
        )
        summary.static_reports += 1
    elif kind == 24:
        if getattr(msg, "partno", 0) == 1:
            cols.add_static(msg.mmsi, t, _NAN, _length(msg.to_bow, msg.to_stern), int(msg.ship_type or 0))
        summary.static_reports += 1
    else:
        summary.other_messages += 1


def decode_lines(lines: Iterable[bytes], summary: ReadSummary) -> _Columns:
    """Decode NMEA lines into columns, counting what was seen in `summary`."""
    cols = _Columns()
    pending_time = _NAN  # from a tag block or $PGHP, for the next AIS sentence
    fragments: dict[tuple, tuple[float, list[AISSentence]]] = {}
    for raw in lines:
        line = raw.strip()
        if not line:
            continue
        try:
            if line[:1] == b"\\":
                end = line.find(b"\\", 1)
                if end < 0:
                    raise ValueError("unterminated tag block")
                tag_time = _tag_block_time(line[1:end])
                if tag_time is not None:
                    pending_time = tag_time
                line = line[end + 1 :]
                if not line:
                    continue
            if line[:1] == b"$":
                if line[1:5] == b"PGHP":
                    pending_time = _pghp_time(line)
                else:
                    summary.other_sentences += 1  # other proprietary/NMEA sentences, e.g. $PSTT
                continue
            star = line.rfind(b"*")
            if line.find(b",", star) > 0:  # some feeds append ",<unix time>" after the checksum
                trailing_time = float(line[line.find(b",", star) + 1 :])
                line = line[: line.find(b",", star)]
                if math.isnan(pending_time):
                    pending_time = trailing_time
            sentence = AISSentence(line)
            if not sentence.is_valid:
                raise ValueError("checksum mismatch")
        except Exception:  # pyais raises several exception types for broken lines
            summary.garbled += 1
            pending_time = _NAN
            continue
        t, pending_time = pending_time, _NAN
        if sentence.frag_cnt > 1:
            key = (sentence.seq_id, sentence.channel, sentence.frag_cnt)
            if sentence.frag_num == 1 or key not in fragments:
                if key in fragments:
                    summary.incomplete += 1
                fragments[key] = (t, [])
            first_time, parts = fragments[key]
            if math.isnan(first_time):
                fragments[key] = (t, parts)
            parts.append(sentence)
            if len(parts) < sentence.frag_cnt:
                continue
            t = fragments.pop(key)[0]
            sentence = AISSentence.assemble_from_iterable(parts)
        try:
            message = sentence.decode()
            _add_message(message, t, cols, summary)
        except Exception:  # a payload pyais cannot decode (truncated, unknown type)
            summary.garbled += 1
    summary.incomplete += len(fragments)
    return cols


def read_nmea(path: str | Path) -> AisFileData:
    """One NMEA file (plain or .gz): its positions, static reports and a summary."""
    path = Path(path)
    summary = ReadSummary(files=[str(path)])
    cols = decode_lines(open_text_lines(path), summary)
    p, s = cols.pos, cols.static
    positions = AisRecords.from_columns(len(p["mmsi"]), **p)
    static = StaticReports(s["mmsi"], s["t"], s["draught"], s["length"], s["ship_type"])
    return AisFileData(positions, static, summary)
