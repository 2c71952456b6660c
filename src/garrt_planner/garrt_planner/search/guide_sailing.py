"""A guide polyline as the search sails it (RRTStar.adopt_guide): via points along it, and the valid
motions of the ship from a state at one via point to those ahead within reach.

Via points lie at most GUIDE_SPACING_STEPS steps apart along the guide, each on the guide's course
over GUIDE_COURSE_STEPS steps either side; one motion reaches at most GUIDE_REACH_STEPS steps along
the guide, or the goal from anywhere, and may cost GUIDE_COST_SLACK more than the part it replaces.
Where no motion is valid the search backs up, at most GUIDE_BACKTRACKS times.
"""

from __future__ import annotations

import numpy as np

from garrt_planner.search.motion_validator import Motions, MotionValidator, ShipMotion
from garrt_planner.search.objective import COST_TOLERANCE, Objective
from garrt_planner.search.steering import Curves, bearing, point_rows, straights

GUIDE_SPACING_STEPS = 1.0 / 3.0
GUIDE_COURSE_STEPS = 0.5
GUIDE_REACH_STEPS = 3.0
GUIDE_COST_SLACK = 0.02
GUIDE_BACKTRACKS = 20


class ViaPoints:
    """Points along a guide (its corners kept; the goal last), their arc lengths, the guide's course
    at each and the guide's cost from its start to each."""

    def __init__(self, guide: np.ndarray, step_m: float, motion: ShipMotion, objective: Objective) -> None:
        self.step_m, self.motion, self.objective = step_m, motion, objective
        spacing = GUIDE_SPACING_STEPS * step_m
        legs = np.hypot(*np.diff(guide, axis=0).T)
        parts = np.maximum(1, np.ceil(legs / spacing)).astype(int)
        fractions = np.concatenate([np.arange(k) / k for k in parts])
        leg = np.repeat(np.arange(len(legs)), parts)
        via = np.vstack([guide[leg] + fractions[:, None] * (guide[leg + 1] - guide[leg]), guide[-1:]])
        along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(via, axis=0).T))])
        window = GUIDE_COURSE_STEPS * step_m
        behind = np.column_stack([np.interp(along - window, along, via[:, k]) for k in range(2)])
        ahead = np.column_stack([np.interp(along + window, along, via[:, k]) for k in range(2)])
        costs = objective.motion_costs(motion.sampled(straights(via[:-1], via[1:])))
        self.points, self.along, self.courses = via, along, bearing(ahead - behind)
        self.cost_along = np.concatenate([[0.0], np.cumsum(costs)])

    def options(self, at: int, position: np.ndarray, course: float, time_s: float,
                validator: MotionValidator) -> list[tuple[int, Motions, int, float]]:  # fmt: skip
        """The valid motions from a state (position, course, reached at time_s) at via point `at` to
        the via points within reach and to the goal, best first:
        those within the slack of the guide's cost, farthest first, then the others by their excess
        over it; each as (via index, motions, the motion's index in them, its cost)."""
        via, along, last = self.points, self.along, len(self.points) - 1
        reach = int(np.searchsorted(along, along[at] + GUIDE_REACH_STEPS * self.step_m, side="right"))
        ahead = np.arange(at + 1, min(max(reach, at + 2), len(via)))
        if ahead[-1] != last:  # the goal from anywhere: a bend near it may be too tight to follow
            ahead = np.append(ahead, last)
        k = len(ahead)
        start, courses = point_rows(position, k), np.full(k, course)
        onto = self.motion.to_states(start, courses, via[ahead], self.courses[ahead]).curves
        free = self.motion.to_points(start, courses, via[ahead]).curves  # arriving on any course
        exists = np.flatnonzero(np.isfinite(np.concatenate([onto.length, free.length])))
        if not len(exists):
            return []
        motions = self.motion.sampled(Curves.joined([onto, free]).select(exists))
        target = np.concatenate([ahead, ahead])[exists]
        cost = self.objective.motion_costs(motions)
        ok = validator.valid(motions, np.full(len(exists), time_s))
        excess = cost - (self.cost_along[target] - self.cost_along[at]) * (1.0 + GUIDE_COST_SLACK)
        within = excess <= COST_TOLERANCE
        # within the slack first, farthest first and then cheapest; the others by their excess
        order = np.lexsort((np.where(within, cost, excess), np.where(within, -target, 0), ~within))
        return [(int(target[i]), motions, int(i), float(cost[i])) for i in order if ok[i]]
