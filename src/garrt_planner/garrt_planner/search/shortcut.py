"""Line-of-sight shortening of a tree path, in the ship's own motions.

From each kept state, jump to the farthest later state that one direct motion reaches (onto that
state's course, so the rest of the path stays as it is; onto the goal on any course) when the new path
is valid as a whole (water at the margin, target domains at its new times, passing sides) and costs no
more than the part it replaces.
"""

from __future__ import annotations

import time

import numpy as np

from garrt_planner.search.motion_validator import MotionValidator
from garrt_planner.search.objective import COST_TOLERANCE, Objective
from garrt_planner.search.search_types import TreePath
from garrt_planner.search.steering import Curves


def path_cost(curves: Curves, validator: MotionValidator, objective: Objective) -> float:
    return float(objective.motion_costs(validator.motion.sampled(curves)).sum()) if len(curves) else 0.0


def _direct(path: TreePath, i: int, j: int, validator: MotionValidator) -> Curves:
    start, course = path.positions[i : i + 1], path.courses[i : i + 1]
    if j == len(path.positions) - 1:
        return validator.motion.to_points(start, course, path.positions[j : j + 1]).curves
    return validator.motion.to_states(
        start, course, path.positions[j : j + 1], path.courses[j : j + 1]
    ).curves


def _valid_shortcut(
    start_length: float, before: Curves, direct: Curves, rest: Curves, validator: MotionValidator
) -> bool:
    """The direct motion in water and clear at its time; the unchanged rest clear at its new times."""
    t_direct = (start_length + float(before.length.sum())) / validator.speed
    if not validator.valid(validator.motion.sampled(direct), np.array([t_direct]))[0]:
        return False
    if not validator.time_dependent or not len(rest):
        return True
    t_rest = (
        t_direct
        + (float(direct.length[0]) + np.concatenate([[0.0], np.cumsum(rest.length)[:-1]])) / validator.speed
    )
    return bool(validator.clear_of_targets(validator.motion.sampled(rest), t_rest).all())


def shorten(
    path: TreePath, validator: MotionValidator, objective: Objective, deadline: float | None = None
) -> TreePath:
    """Greedy shortcuts that keep the path valid and never raise its cost; past `deadline` (a
    time.perf_counter() value) it stops with the path so far, which is valid."""
    i = 0
    while i < len(path.positions) - 2:
        for j in range(len(path.positions) - 1, i + 1, -1):
            # checked per shortcut: one pass over j costs tens of milliseconds on a long path
            if deadline is not None and time.perf_counter() >= deadline:
                return path
            direct = _direct(path, i, j, validator)
            if not np.isfinite(direct.length[0]):
                continue
            replaced = path_cost(path.curves.select(slice(i, j)), validator, objective)
            if path_cost(direct, validator, objective) > replaced + COST_TOLERANCE:
                continue
            rest = path.curves.select(slice(j, None))
            if _valid_shortcut(path.start_length_m, path.curves.select(slice(0, i)), direct, rest, validator):
                curves = Curves.joined([path.curves.select(slice(0, i)), direct, rest])
                keep = np.r_[0 : i + 1, j : len(path.positions)]
                courses = np.concatenate([path.courses[:1], curves.end_course])
                path = TreePath(path.positions[keep], courses, curves, path.start_length_m)
                break
        i += 1
    return path
