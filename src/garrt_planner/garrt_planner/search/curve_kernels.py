"""Compiled loops of the search's hot path: steering, polylines and density integrals of ship curves.

A curve is a turn, a straight and a turn at one radius R (see steering.py for the conventions),
given as a row (side1, turn1, straight, side2, turn2) with its start (east, north) and course. Each
function works on k curves at once and is compiled with numba: one curve costs a few hundred
nanoseconds, where the same arithmetic in numpy costs tens of microseconds in call overhead per batch
(`bench/bench_planner.py` times the search with these loops compiled and interpreted, side by side).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

TWO_PI = 2.0 * math.pi
FULL_TURN_TOLERANCE = 1e-9  # a turn this close to 2 pi is a turn of 0 (rounding of the course)
SIDE1, TURN1, STRAIGHT, SIDE2, TURN2 = range(5)


@njit(cache=True)
def _turn_angle(side: float, course_from: float, course_to: float) -> float:
    angle = (side * (course_to - course_from)) % TWO_PI
    return 0.0 if angle > TWO_PI - FULL_TURN_TOLERANCE else angle


@njit(cache=True)
def _turn_then_straight(sx, sy, course, tx, ty, radius, out) -> None:
    """The shorter turn-straight curve from (sx, sy, course) to (tx, ty); straight = inf if none."""
    best = math.inf
    out[SIDE1], out[TURN1], out[STRAIGHT], out[SIDE2], out[TURN2] = 1.0, 0.0, math.inf, 1.0, 0.0
    for side in (1.0, -1.0):
        ox = sx + side * radius * math.cos(course)
        oy = sy - side * radius * math.sin(course)
        vx, vy = tx - ox, ty - oy
        rho2 = vx * vx + vy * vy
        if rho2 < radius * radius * (1.0 - 1e-12):
            continue
        straight = math.sqrt(max(rho2 - radius * radius, 0.0))
        turn = _turn_angle(side, course, math.atan2(vx, vy) + side * math.atan2(radius, straight))
        if radius * turn + straight < best:
            best = radius * turn + straight
            out[SIDE1], out[TURN1], out[STRAIGHT], out[SIDE2] = side, turn, straight, side


@njit(cache=True)
def _turn_straight_turn(sx, sy, course, tx, ty, end_course, radius, out) -> None:
    """The shortest turn-straight-turn curve between two states; straight = inf if none."""
    best = math.inf
    out[SIDE1], out[TURN1], out[STRAIGHT], out[SIDE2], out[TURN2] = 1.0, 0.0, math.inf, 1.0, 0.0
    for s1 in (1.0, -1.0):
        c1x = sx + s1 * radius * math.cos(course)
        c1y = sy - s1 * radius * math.sin(course)
        for s2 in (1.0, -1.0):
            c2x = tx + s2 * radius * math.cos(end_course)
            c2y = ty - s2 * radius * math.sin(end_course)
            dx, dy = c2x - c1x, c2y - c1y
            d2 = dx * dx + dy * dy
            if s1 == s2:  # outer tangent: the straight is parallel to the line of centres
                straight, middle = math.sqrt(d2), math.atan2(dx, dy)
            else:  # inner tangent
                if d2 < 4.0 * radius * radius * (1.0 - 1e-12):
                    continue
                straight = math.sqrt(max(d2 - 4.0 * radius * radius, 0.0))
                middle = math.atan2(dx, dy) + s1 * math.atan2(2.0 * radius, straight)
            turn1 = _turn_angle(s1, course, middle)
            turn2 = _turn_angle(s2, middle, end_course)
            if radius * (turn1 + turn2) + straight < best:
                best = radius * (turn1 + turn2) + straight
                out[SIDE1], out[TURN1], out[STRAIGHT], out[SIDE2], out[TURN2] = s1, turn1, straight, s2, turn2


@njit(cache=True)
def turn_then_straight(
    starts: np.ndarray, courses: np.ndarray, targets: np.ndarray, radius: float
) -> np.ndarray:
    """(k, 5) curve rows from k states to k points."""
    out = np.empty((len(courses), 5))
    for i in range(len(courses)):
        _turn_then_straight(
            starts[i, 0], starts[i, 1], courses[i], targets[i, 0], targets[i, 1], radius, out[i]
        )
    return out


@njit(cache=True)
def turn_straight_turn(
    starts: np.ndarray, courses: np.ndarray, targets: np.ndarray, end_courses: np.ndarray, radius: float
) -> np.ndarray:
    """(k, 5) curve rows from k states to k states."""
    out = np.empty((len(courses), 5))
    for i in range(len(courses)):
        _turn_straight_turn(starts[i, 0], starts[i, 1], courses[i], targets[i, 0], targets[i, 1], end_courses[i],
                            radius, out[i])  # fmt: skip
    return out


@njit(cache=True)
def _arc_point(x, y, course, side, radius, phi):
    """Where a turn of `side` from (x, y, course) is after turning phi: x, y, course. No turn is the
    start exactly: a polyline's repeated points are then true zero chords, never a rounding step
    across a target's track line that one batch sees and another does not."""
    if phi == 0.0:
        return x, y, course
    ox = x + side * radius * math.cos(course)
    oy = y - side * radius * math.sin(course)
    heading = course + side * phi
    return ox - side * radius * math.cos(heading), oy + side * radius * math.sin(heading), heading


@njit(cache=True)
def _position(x, y, course, row, radius, s):
    """Position and course at arc length s along one curve."""
    arc1 = radius * row[TURN1]
    if s <= arc1 and radius > 0.0:
        return _arc_point(x, y, course, row[SIDE1], radius, s / radius)
    x, y, course = _arc_point(x, y, course, row[SIDE1], radius, row[TURN1])
    along = min(s - arc1, row[STRAIGHT])
    x, y = x + along * math.sin(course), y + along * math.cos(course)
    beyond = s - arc1 - row[STRAIGHT]
    if beyond <= 0.0 or radius == 0.0:
        return x, y, course
    return _arc_point(x, y, course, row[SIDE2], radius, min(beyond / radius, row[TURN2]))


@njit(cache=True)
def ends(starts: np.ndarray, courses: np.ndarray, rows: np.ndarray, radius: float) -> np.ndarray:
    """(k, 2) end points [east, north] of the curves."""
    out = np.empty((len(courses), 2))
    for i in range(len(courses)):
        length = radius * (rows[i, TURN1] + rows[i, TURN2]) + rows[i, STRAIGHT]
        out[i, 0], out[i, 1], _ = _position(starts[i, 0], starts[i, 1], courses[i], rows[i], radius, length)
    return out


@njit(cache=True)
def positions_at(
    starts: np.ndarray, courses: np.ndarray, rows: np.ndarray, radius: float, s: np.ndarray
) -> np.ndarray:
    """(k, 2) points at arc lengths s (k,) along the curves (clipped to their lengths)."""
    out = np.empty((len(courses), 2))
    for i in range(len(courses)):
        length = radius * (rows[i, TURN1] + rows[i, TURN2]) + rows[i, STRAIGHT]
        out[i, 0], out[i, 1], _ = _position(
            starts[i, 0], starts[i, 1], courses[i], rows[i], radius, min(s[i], length)
        )
    return out


@njit(cache=True)
def _chords(turn: float, chord_angle: float) -> int:
    """How many chords of at most chord_angle a turn of `turn` radians takes (0 for no turn)."""
    return math.ceil(turn / chord_angle) if turn > 0.0 else 0


@njit(cache=True)
def polylines(
    starts: np.ndarray, courses: np.ndarray, rows: np.ndarray, radius: float, chord_angle: float
) -> tuple[np.ndarray, np.ndarray]:
    """Points (k, m, 2) along each curve and their arc lengths (k, m): each turn cut into chords of at
    most `chord_angle`, the same number of points for every curve (short turns repeat their last
    point). A curve's chords do not depend on the other curves of the batch, so that a motion checked
    among others is checked as it is alone or within its whole track."""
    k = len(courses)
    n1, n2 = 1, 0
    for i in range(k):
        n1 = max(n1, _chords(rows[i, TURN1], chord_angle))
        n2 = max(n2, _chords(rows[i, TURN2], chord_angle))
    m = n1 + 2 + n2
    points, lengths = np.empty((k, m, 2)), np.empty((k, m))
    for i in range(k):
        x, y, course, row = starts[i, 0], starts[i, 1], courses[i], rows[i]
        own1, own2 = max(1, _chords(row[TURN1], chord_angle)), max(1, _chords(row[TURN2], chord_angle))
        for j in range(n1 + 1):
            phi = row[TURN1] * min(j, own1) / own1
            points[i, j, 0], points[i, j, 1], _ = _arc_point(x, y, course, row[SIDE1], radius, phi)
            lengths[i, j] = radius * phi
        mx, my, mc = _arc_point(x, y, course, row[SIDE1], radius, row[TURN1])
        mx, my = mx + row[STRAIGHT] * math.sin(mc), my + row[STRAIGHT] * math.cos(mc)
        points[i, n1 + 1, 0], points[i, n1 + 1, 1] = mx, my
        lengths[i, n1 + 1] = radius * row[TURN1] + row[STRAIGHT]
        for j in range(1, n2 + 1):
            phi = row[TURN2] * min(j, own2) / own2
            points[i, n1 + 1 + j, 0], points[i, n1 + 1 + j, 1], _ = _arc_point(
                mx, my, mc, row[SIDE2], radius, phi
            )
            lengths[i, n1 + 1 + j] = lengths[i, n1 + 1] + radius * phi
    return points, lengths


# The rule of DensityGrid.values_at, kept apart: it runs per sample inside the compiled integral (a
# scipy call there costs a Python round trip a point), in float64 where map_coordinates works in the
# grid's float32, so the two differ in the last bits.
@njit(cache=True)
def _bilinear(values, north0, east0, resolution, east, north):
    """F at a point: bilinear between cell centres, 0 outside the outermost ones."""
    rows, cols = values.shape
    r, c = (north - north0) / resolution, (east - east0) / resolution
    if not (0.0 <= r <= rows - 1.0 and 0.0 <= c <= cols - 1.0):
        return 0.0
    r0, c0 = min(int(r), rows - 2), min(int(c), cols - 2)
    fr, fc = r - r0, c - c0
    top = values[r0, c0] + (values[r0, c0 + 1] - values[r0, c0]) * fc
    bottom = values[r0 + 1, c0] + (values[r0 + 1, c0 + 1] - values[r0 + 1, c0]) * fc
    return top + (bottom - top) * fr


@njit(cache=True)
def discomfort_integrals(
    starts: np.ndarray, courses: np.ndarray, rows: np.ndarray, radius: float,
    values: np.ndarray, north0: float, east0: float, resolution: float,
) -> np.ndarray:  # fmt: skip
    """Integral of (1 - F) ds [m] along each curve: trapezoid rule, samples at most half a cell apart."""
    out = np.empty(len(courses))
    for i in range(len(courses)):
        row = rows[i]
        length = radius * (row[TURN1] + row[TURN2]) + row[STRAIGHT]
        steps = max(1, math.ceil(2.0 * length / resolution))
        ds = length / steps
        total = 0.0
        for j in range(steps + 1):
            x, y, _ = _position(starts[i, 0], starts[i, 1], courses[i], row, radius, j * ds)
            weight = 0.5 if j == 0 or j == steps else 1.0
            total += weight * (1.0 - _bilinear(values, north0, east0, resolution, x, y))
        out[i] = total * ds
    return out


@njit(cache=True)
def _chord_bad(ax, ay, bx, by, basis, semi, j) -> tuple[bool, float, float, float, float]:
    """Whether chord A + s B (world, relative to target j) enters j's comfort zone; its body frame too.
    semi[j] = (along, across) of the zone, then of its inner zone: a chord that starts inside the zone
    is held to the inner one (the own ship already was inside when the plan began)."""
    a0 = ax * basis[j, 0, 0] + ay * basis[j, 1, 0]  # ahead
    a1 = ax * basis[j, 0, 1] + ay * basis[j, 1, 1]  # starboard
    b0 = bx * basis[j, 0, 0] + by * basis[j, 1, 0]
    b1 = bx * basis[j, 0, 1] + by * basis[j, 1, 1]
    sa0, sa1 = a0 / semi[j, 0], a1 / semi[j, 1]
    k = 2 if sa0 * sa0 + sa1 * sa1 < 1.0 else 0
    sa0, sa1, sb0, sb1 = a0 / semi[j, k], a1 / semi[j, k + 1], b0 / semi[j, k], b1 / semi[j, k + 1]
    bb = sb0 * sb0 + sb1 * sb1
    s = min(max(-(sa0 * sb0 + sa1 * sb1) / bb, 0.0), 1.0) if bb > 0.0 else 0.0
    c0, c1 = sa0 + s * sb0, sa1 + s * sb1
    return c0 * c0 + c1 * c1 < 1.0, a0, a1, b0, b1


@njit(cache=True)
def _beyond_reach(start, ta, tb, reach, position, velocity, semi) -> bool:
    """Whether a target's zone (within its largest semi-axis of its centre) stays beyond `reach` of
    `start` while its centre moves from its place at ta to its place at tb."""
    px, py = position[0] + ta * velocity[0] - start[0], position[1] + ta * velocity[1] - start[1]
    dx, dy = (tb - ta) * velocity[0], (tb - ta) * velocity[1]
    dd = dx * dx + dy * dy
    s = min(max(-(px * dx + py * dy) / dd, 0.0), 1.0) if dd > 0.0 else 0.0
    nearest = math.hypot(px + s * dx, py + s * dy)
    return nearest > reach + max(max(semi[0], semi[1]), max(semi[2], semi[3]))


@njit(cache=True)
def _chord_clear(start, end, t0, t1, positions, velocities, basis, semi_axes, rules, j) -> bool:
    """Whether one chord, sailed from `start` at t0 to `end` at t1, keeps out of target j's zone and
    off the forbidden parts of its body axes."""
    ax = start[0] - positions[j, 0] - t0 * velocities[j, 0]
    ay = start[1] - positions[j, 1] - t0 * velocities[j, 1]
    bx = end[0] - start[0] - (t1 - t0) * velocities[j, 0]
    by = end[1] - start[1] - (t1 - t0) * velocities[j, 1]
    inside, a0, a1, b0, b1 = _chord_bad(ax, ay, bx, by, basis, semi_axes, j)
    if inside:
        return False
    for r in range(len(rules)):
        if int(rules[r, 0]) != j:
            continue
        a_cross, b_cross = (a0, b0) if rules[r, 1] == 0.0 else (a1, b1)
        a_other, b_other = (a1, b1) if rules[r, 1] == 0.0 else (a0, b0)
        if b_cross == 0.0:
            continue
        s = -a_cross / b_cross
        if 0.0 <= s <= 1.0 and rules[r, 2] <= a_other + s * b_other <= rules[r, 3]:
            return False
    return True


@njit(cache=True)
def chords_clear(
    starts: np.ndarray, ends: np.ndarray, t0: np.ndarray, t1: np.ndarray, positions: np.ndarray,
    velocities: np.ndarray, basis: np.ndarray, semi_axes: np.ndarray, rules: np.ndarray, per_motion: int,
) -> np.ndarray:  # fmt: skip
    """For k motions of `per_motion` chords each (chord c sailed from starts[c] at t0[c] to ends[c] at
    t1[c]): True where no chord enters a target's comfort zone (the ellipse of semi_axes (m, 4): along,
    across, and the inner zone's along, across for a chord that starts inside the zone, in the target's
    body frame, closed form on the chord's linear relative motion) or crosses a target's body axis in a
    forbidden part. rules (r, 4): target index, axis crossed (0: beam line, 1: track line), and the
    forbidden [from, to] of the other body coordinate there."""
    out = np.ones(len(starts) // per_motion, dtype=np.bool_)
    ruled = np.zeros(len(positions), dtype=np.bool_)
    for r in range(len(rules)):
        ruled[int(rules[r, 0])] = True
    for motion in range(len(out)):
        first, last = motion * per_motion, (motion + 1) * per_motion
        reach = 0.0  # no point of the motion lies farther than its polyline's length from its start
        for c in range(first, last):
            reach += math.hypot(ends[c, 0] - starts[c, 0], ends[c, 1] - starts[c, 1])
        for j in range(len(positions)):
            if not ruled[j] and _beyond_reach(starts[first], t0[first], t1[last - 1], reach, positions[j],
                                              velocities[j], semi_axes[j]):  # fmt: skip
                continue
            for c in range(first, last):
                if not _chord_clear(starts[c], ends[c], t0[c], t1[c], positions, velocities, basis,
                                    semi_axes, rules, j):  # fmt: skip
                    out[motion] = False
                    break
            if not out[motion]:
                break
    return out


def _compile() -> None:
    """Compile (or load from numba's cache) every loop now, not inside the first plan's time budget."""
    starts, courses, targets = np.zeros((1, 2)), np.zeros(1), np.ones((1, 2))
    rows = turn_then_straight(starts, courses, targets, 1.0)
    turn_straight_turn(starts, courses, targets, courses, 1.0)
    ends(starts, courses, rows, 1.0)
    positions_at(starts, courses, rows, 1.0, courses)
    polylines(starts, courses, rows, 1.0, 0.1)
    discomfort_integrals(starts, courses, rows, 1.0, np.zeros((2, 2)), 0.0, 0.0, 1.0)
    chords_clear(starts, targets, courses, courses, starts, starts, np.ones((1, 2, 2)), np.ones((1, 4)),
                 np.zeros((1, 4)), 1)  # fmt: skip


_compile()
