"""Does the cross-track allowance bound what the simulated own ship strays? Worst-case tracks, sailed.

The planner keeps each track a cross-track allowance from unsafe water: by default 1.25 (U T)^2 / R,
at least 10 m (search/motion_validator.py), fitted to a straight that meets one turn. Here the
project's simulated own ship (garrt_ais_sim: the Nomoto model turning at R at full rudder, the LOS
track controller leading its turns by T) sails, in open water, the waypoint tracks that stress it
most: single turns of 30-170 deg, and S-bends (a turn straight into the opposite one: the curvature
jumps by 2/R) of 90/90 and 137/137 deg with 0-6 U T of straight between, for ships of 50-300 m at
radii of 2-4 lengths (100-800 m) and 8-16 kn, T the project's default of 0.7 L / U.

For each track: the largest distance of the sailed positions from the planned track, as a ratio to
the allowance (> 1: the allowance is not a bound). The worst ratio per manoeuvre is the figure; the
S-bends are also given against twice the allowance (a reversal counted as the 2/R jump).

    python bench/bench_allowance.py
Writes bench/results/allowance.json.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
for _package in ("garrt_enc", "garrt_ais_sim", "garrt_planner"):
    sys.path.insert(0, str(REPO / "src" / _package))

import shapely  # noqa: E402

from garrt_ais_sim.ship.simulation import sail, simulated_ship  # noqa: E402
from garrt_ais_sim.ship.track_controller import wheel_over_radii  # noqa: E402
from garrt_ais_sim.ship.track_geometry import sample_track, waypoint_track  # noqa: E402
from garrt_ais_sim.ship.vessel_model import ShipState  # noqa: E402
from garrt_enc.units import KNOT_M_S  # noqa: E402
from garrt_planner.encounter.kinematics import OwnShip  # noqa: E402
from garrt_planner.search.motion_validator import default_cross_track_allowance  # noqa: E402

LENGTHS_M = (50.0, 150.0, 300.0)
RADII_PER_LENGTH = (2.0, 3.0, 4.0)  # clipped to 100-800 m
SPEEDS_KN = (8.0, 12.0, 16.0)
SINGLE_TURNS_DEG = (30.0, 90.0, 137.0, 170.0)
S_BENDS_DEG = (90.0, 137.0)
STRAIGHTS_UT = (0.0, 1.0, 2.0, 4.0, 6.0)  # straight between the turns of an S-bend, in U T
LEG_M = 3000.0  # straight before and after the manoeuvre, beyond its wheel-over: the ship settles on it
STEP_S, SPACING_M = 1.0, 2.0
RESULT = REPO / "bench" / "results" / "allowance.json"


def _heading(course: float) -> np.ndarray:
    """(north, east) unit vector of a course."""
    return np.array([math.cos(course), math.sin(course)])


def single_turn(turn_deg: float, radius: float) -> np.ndarray:
    """Waypoints (north, east) of a leg north, then one turn to starboard; each leg holds the turn's
    wheel-over distance R tan(turn / 2) and LEG_M more."""
    leg = radius * math.tan(math.radians(turn_deg) / 2.0) + LEG_M
    corner = np.array([leg, 0.0])
    return np.array([[0.0, 0.0], corner, corner + leg * _heading(math.radians(turn_deg))])


def s_bend(turn_deg: float, straight_m: float, radius: float) -> np.ndarray:
    """Waypoints of a leg north, a turn to starboard, `straight_m` of straight, the same turn to port:
    the middle leg holds both wheel-over distances R tan(turn / 2) and the straight."""
    turn = math.radians(turn_deg)
    wheel_over = radius * math.tan(turn / 2.0)
    first = np.array([wheel_over + LEG_M, 0.0])
    second = first + (2.0 * wheel_over + straight_m) * _heading(turn)
    return np.array([[0.0, 0.0], first, second, second + (wheel_over + LEG_M) * _heading(0.0)])


def stray_m(points: np.ndarray, length: float, radius: float, speed: float, nomoto_t_s: float) -> float:
    """The largest distance of the simulated ship's positions from the planned track."""
    waypoints = np.column_stack([points, wheel_over_radii(points, radius)])
    ship = simulated_ship(ShipState(0.0, 0.0, 0.0, speed), length, radius, nomoto_t_s)
    length_m = float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
    sailed = sail(ship, [tuple(w) for w in waypoints], STEP_S, 4.0 * length_m / speed)
    planned, _ = sample_track(waypoint_track(waypoints), SPACING_M)
    track = shapely.LineString(planned[:, ::-1])
    return float(shapely.distance(track, shapely.points(sailed[:, [2, 1]])).max())


def ships() -> list[OwnShip]:
    hulls = sorted(
        {(length, min(800.0, max(100.0, k * length))) for length in LENGTHS_M for k in RADII_PER_LENGTH}
    )
    return [
        OwnShip(0.0, 0.0, 0.0, kn * KNOT_M_S, length, 0, 5.0, radius)
        for length, radius in hulls
        for kn in SPEEDS_KN
    ]


def manoeuvres(own: OwnShip) -> dict[str, np.ndarray]:
    lag = own.speed * own.yaw_time_constant
    out = {f"turn {t:g}": single_turn(t, own.turning_radius) for t in SINGLE_TURNS_DEG}
    for t in S_BENDS_DEG:
        for k in STRAIGHTS_UT:
            out[f"S {t:g}/{t:g}, {k:g} U T between"] = s_bend(t, k * lag, own.turning_radius)
    return out


def main() -> int:
    started = time.perf_counter()
    rows = []
    for own in ships():
        allowance = default_cross_track_allowance(own)
        for name, points in manoeuvres(own).items():
            stray = stray_m(points, own.length, own.turning_radius, own.speed, own.yaw_time_constant)
            rows.append({"manoeuvre": name, "length_m": own.length, "radius_m": own.turning_radius,
                         "speed_kn": round(own.speed / KNOT_M_S, 3), "allowance_m": allowance, "stray_m": stray,
                         "ratio": stray / allowance})  # fmt: skip
        print(f"bench_allowance: L {own.length:.0f} m, R {own.turning_radius:.0f} m, "
              f"{own.speed / KNOT_M_S:.0f} kn: worst {max(r['ratio'] for r in rows[-len(manoeuvres(own)):]):.2f}",
              file=sys.stderr, flush=True)  # fmt: skip
    worst = {}
    for r in rows:
        if r["ratio"] > worst.get(r["manoeuvre"], {"ratio": -1.0})["ratio"]:
            worst[r["manoeuvre"]] = r
    report = {
        "allowance": "max(10 m, 1.25 (U T)^2 / R), T = 0.7 L / U",
        "worst_ratio": {name: round(r["ratio"], 3) for name, r in worst.items()},
        "worst_ratio_s_bends_against_twice_the_allowance": {
            name: round(r["ratio"] / 2.0, 3) for name, r in worst.items() if name.startswith("S ")
        },
        "worst_case": worst, "runs": rows, "wall_time_s": time.perf_counter() - started,
    }  # fmt: skip
    print(
        json.dumps(
            {k: report[k] for k in ("worst_ratio", "worst_ratio_s_bends_against_twice_the_allowance")},
            indent=1,
        )
    )
    RESULT.parent.mkdir(parents=True, exist_ok=True)
    RESULT.write_text(json.dumps(report, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
