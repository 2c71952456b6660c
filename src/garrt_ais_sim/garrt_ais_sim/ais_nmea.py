"""Raw AIS NMEA (!AIVDM / !AIVDO / !BSVDM ...) -> columnar records, decoded with pyais.

Understands multi-sentence messages, NMEA 4.10 tag blocks (`\\c:<unix time>,...*hh\\`, on the
sentence's line or on a line of their own) and the Danish Maritime Authority's `$PGHP` timestamp
sentences, or a POSIX time appended after the checksum (`...*hh,1411920140`). A timestamp applies to the next AIS sentence; a message takes the time of its first
timed fragment. Plain, gzip or zip files, decoded in blocks. Garbled lines (bad checksum, unknown sentence, undecodable
payload) are counted in the summary and skipped, never fatal.
"""

from __future__ import annotations

import calendar
import dataclasses
import math
from collections.abc import Iterable, Iterator

from pyais.messages import AISSentence

from garrt_ais_sim.ais_records import (
    KNOT_M_S,
    NAV_STATUS_UNDEFINED,
    AisFileData,
    AisRecords,
    ReadSummary,
    StaticReports,
)
from garrt_ais_sim.ais_source import AisPiece, text_chunks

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

CHUNK_BYTES = 4 << 20  # NMEA text decoded per block
WARMUP_BYTES = 4096  # read before a byte range to learn its first messages' fragments and times

_DEG = math.pi / 180.0
_NAN = math.nan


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


class NmeaDecoder:
    """Decodes NMEA lines into columns, keeping multi-sentence and timestamp state between calls.

    Lines fed with owned=False only build up that state (the lines before a piece's byte range:
    a message completed there belongs to the previous piece); they are neither decoded into
    columns nor counted.
    """

    def __init__(self) -> None:
        self.cols = _Columns()
        self.summary = ReadSummary()
        self._pending_time = _NAN  # from a tag block or $PGHP, for the next AIS sentence
        self._fragments: dict[tuple, tuple[float, list[AISSentence]]] = {}

    def feed(self, lines: Iterable[bytes], owned: bool = True) -> None:
        for raw in lines:
            self._line(raw.strip(), owned)

    def _line(self, line: bytes, owned: bool) -> None:
        if not line:
            return
        summary = self.summary if owned else ReadSummary()
        try:
            sentence = self._sentence(line, summary)
        except Exception:  # pyais raises several exception types for broken lines
            summary.garbled += 1
            self._pending_time = _NAN
            return
        if sentence is None:
            return
        t, self._pending_time = self._pending_time, _NAN
        if sentence.frag_cnt > 1:
            assembled = self._assemble(sentence, t, summary)
            if assembled is None:
                return
            t, sentence = assembled
        if not owned:
            return
        try:
            _add_message(sentence.decode(), t, self.cols, summary)
        except Exception:  # a payload pyais cannot decode (truncated, unknown type)
            summary.garbled += 1

    def _sentence(self, line: bytes, summary: ReadSummary) -> AISSentence | None:
        """The AIS sentence of a line (None for timestamp-only and other sentences)."""
        if line[:1] == b"\\":
            end = line.find(b"\\", 1)
            if end < 0:
                raise ValueError("unterminated tag block")
            tag_time = _tag_block_time(line[1:end])
            if tag_time is not None:
                self._pending_time = tag_time
            line = line[end + 1 :]
            if not line:
                return None
        if line[:1] == b"$":
            if line[1:5] == b"PGHP":
                self._pending_time = _pghp_time(line)
            else:
                summary.other_sentences += 1  # other proprietary/NMEA sentences, e.g. $PSTT
            return None
        star = line.rfind(b"*")
        if line.find(b",", star) > 0:  # some feeds append ",<unix time>" after the checksum
            trailing_time = float(line[line.find(b",", star) + 1 :])
            line = line[: line.find(b",", star)]
            if math.isnan(self._pending_time):
                self._pending_time = trailing_time
        sentence = AISSentence(line)
        if not sentence.is_valid:
            raise ValueError("checksum mismatch")
        return sentence

    def _assemble(self, sentence: AISSentence, t: float, summary: ReadSummary):
        """(time, whole message) once the last fragment arrived, else None."""
        key = (sentence.seq_id, sentence.channel, sentence.frag_cnt)
        if sentence.frag_num == 1:
            if key in self._fragments:
                summary.incomplete += 1
            self._fragments[key] = (t, [])
        elif key not in self._fragments:
            summary.incomplete += 1  # a continuation without its first fragment
            return None
        first_time, parts = self._fragments[key]
        if math.isnan(first_time):
            self._fragments[key] = (t, parts)
        parts.append(sentence)
        if len(parts) < sentence.frag_cnt:
            return None
        t = self._fragments.pop(key)[0]
        return t, AISSentence.assemble_from_iterable(parts)

    def finish(self) -> None:
        """End of the stream: fragments still waiting are incomplete messages."""
        self.summary.incomplete += len(self._fragments)
        self._fragments.clear()

    def take_block(self) -> AisFileData:
        """The positions, static reports and counts decoded since the last call."""
        p, s = self.cols.pos, self.cols.static
        positions = AisRecords.from_columns(len(p["mmsi"]), **p)
        static = StaticReports(s["mmsi"], s["t"], s["draught"], s["length"], s["ship_type"])
        block = AisFileData(positions, static, self.summary)
        self.cols, self.summary = _Columns(), ReadSummary()
        return block


def iter_nmea_blocks(piece: AisPiece, chunk_bytes: int = CHUNK_BYTES) -> Iterator[AisFileData]:
    """The piece's messages in blocks. A byte range after the file's start is entered WARMUP_BYTES
    early so that the fragments and timestamp lines just before it are known: a message belongs to
    the piece holding the line that completes it."""
    decoder = NmeaDecoder()
    if piece.start > 0:
        warmup = dataclasses.replace(piece, start=max(0, piece.start - WARMUP_BYTES), end=piece.start)
        for chunk in text_chunks(warmup, WARMUP_BYTES):
            decoder.feed(_from_first_message(chunk.data.splitlines()), owned=False)
    for chunk in text_chunks(piece, chunk_bytes):
        decoder.feed(chunk.data.splitlines())
        if chunk.corrupt:
            decoder.summary.corrupt_blocks += 1
            decoder.summary.skipped_bytes += chunk.lost_bytes
        block = decoder.take_block()
        block.input_bytes = chunk.input_bytes
        yield block
    if piece.end < 0:  # the stream's end: fragments still waiting are incomplete messages
        decoder.finish()
        yield decoder.take_block()


def _from_first_message(lines: list[bytes]) -> list[bytes]:
    """The lines from the first one that is not a message's later fragment (the warm-up may start
    in the middle of a multi-sentence message whose first fragment is further back)."""
    for k, line in enumerate(lines):
        fields = line.split(b"\\")[-1].split(b",")
        if not (line.strip().startswith((b"!", b"\\")) and len(fields) > 2 and fields[2] not in (b"1", b"")):
            return lines[k:]
    return []
