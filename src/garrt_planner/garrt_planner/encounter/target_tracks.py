"""Target tracks by MMSI from AIS reports and tracked-target states, dropped when stale.

Each track holds the latest state (local frame) and the time it was observed; at a query time
the track is dead-reckoned to that time at constant course and speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from garrt_planner.encounter.kinematics import Vessel

DEFAULT_TIMEOUT_S = 180.0  # AIS class A reports every 2-10 s underway; 3 min without one is a lost track
DEFAULT_LENGTH_M = 100.0  # used when a report carries no length (unknown dimensions)
MAX_SPEED_M_S = 40.0  # about 78 kn: faster reports are treated as garbage


@dataclass(frozen=True)
class Track:
    vessel: Vessel  # state at `time_s`
    time_s: float


class TargetTracks:
    def __init__(self, timeout_s: float = DEFAULT_TIMEOUT_S) -> None:
        self.timeout_s = timeout_s
        self._tracks: dict[int, Track] = {}

    def update(self, vessel: Vessel, time_s: float) -> str | None:
        """Take a new observation; returns why it was refused (NaN, absurd speed, ...) or None."""
        fields = (vessel.east, vessel.north, vessel.course, vessel.speed, time_s)
        if not all(math.isfinite(v) for v in fields):
            return f"target {vessel.mmsi}: NaN or infinite field"
        if not 0.0 <= vessel.speed <= MAX_SPEED_M_S:
            return f"target {vessel.mmsi}: speed {vessel.speed:.1f} m/s out of range"
        if not (math.isfinite(vessel.length) and 0.0 < vessel.length < 500.0):
            vessel = Vessel(
                vessel.east, vessel.north, vessel.course, vessel.speed, DEFAULT_LENGTH_M, vessel.mmsi
            )
        known = self._tracks.get(vessel.mmsi)
        if known is not None and known.time_s > time_s:
            return None  # an older report arriving late changes nothing
        self._tracks[vessel.mmsi] = Track(vessel, time_s)
        return None

    def drop_stale(self, now_s: float) -> list[int]:
        """Forget tracks not observed within the timeout; returns their MMSIs."""
        stale = [mmsi for mmsi, track in self._tracks.items() if now_s - track.time_s > self.timeout_s]
        for mmsi in stale:
            del self._tracks[mmsi]
        return stale

    def vessels_at(self, now_s: float) -> list[Vessel]:
        """Every live track dead-reckoned to `now_s`."""
        out = []
        for track in self._tracks.values():
            east, north = track.vessel.position_at(now_s - track.time_s)
            v = track.vessel
            out.append(Vessel(float(east), float(north), v.course, v.speed, v.length, v.mmsi))
        return out

    def __len__(self) -> int:
        return len(self._tracks)
