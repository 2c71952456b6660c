"""The grounding-aware RRT* search (the paper's Algorithm 1) over ship states, with informed sampling.

Sample -> NearestNode -> ExtendTowards -> Feasible -> Near -> BestParent -> InsertNode -> ReWire,
anytime: it keeps the best path to the goal and stops at a time budget or an iteration cap (with an
iteration cap only, a seed gives an identical result).

A node is a state: a position and the course the ship holds there. The root is the own ship's
position and current course. A new node is reached from a parent by the ship's own motion (a turn
of the minimum turning radius, then a straight: motion_validator.ShipMotion) and holds the course
that motion arrives on, so the first motion of every path is the turn from the current course and no
path turns on the spot. A rewire keeps the course of a node that has children (the new motion is a
turn-straight-turn onto it), so the motions below it do not change; they only move in time, and the
rewire is refused unless they stay clear of the targets. A leaf takes whatever course its new motion
arrives on.

The search knows the problem through three injected parts only: the motion validator (which motions
may be sailed, at what times), the objective (their cost, its admissible lower bound and informed
set) and the sampler. Nodes carry the sailed length from the root: the time the own ship reaches
them is length / speed, because the target domains and passing sides depend on time.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence

import numpy as np

from garrt_planner.search.guide_sailing import GUIDE_BACKTRACKS, ViaPoints
from garrt_planner.search.motion_validator import Motions, MotionValidator
from garrt_planner.search.nearest import GridNeighbours, Neighbours
from garrt_planner.search.objective import COST_TOLERANCE, Objective
from garrt_planner.search.samplers import Ellipse, InformedSampler
from garrt_planner.search.search_types import Root, SearchParameters, SearchResult, TreePath
from garrt_planner.search.steering import Curves, point_rows

# A new node this many steps from the goal tries a direct motion to it: a turn onto the goal needs
# room that nodes within one step rarely have.
GOAL_REACH_STEPS = 3.0
# nodes the tree's arrays hold before they grow (a large iteration cap is not allocated up front)
INITIAL_CAPACITY = 20000


def rrt_star_gamma(area_m2: float) -> float:
    """Karaman & Frazzoli (2011) bound for d = 2: gamma > 2 (1 + 1/d)^(1/d) (mu(X_free) / zeta_d)^(1/d)."""
    return 2.0 * math.sqrt(1.5) * math.sqrt(area_m2 / math.pi) * 1.0001


class RRTStar:
    """One search from the own ship's state to a goal point."""

    def __init__(
        self,
        validator: MotionValidator,
        objective: Objective,
        sampler: InformedSampler,
        goal: tuple[float, float],
        params: SearchParameters,
        root: Root | None = None,
    ) -> None:
        self.validator, self.objective, self.sampler, self.params = validator, objective, sampler, params
        self.motion = validator.motion
        own = validator.own_ship
        root = root or Root(own.position, own.course)
        self.start, self.root_length = np.asarray(root.position, float), root.length_m
        self.goal = np.array(goal, float)
        self.speed = own.speed
        self.gamma = params.gamma_m or rrt_star_gamma(validator.area.area_m2)
        self.rng = np.random.default_rng(params.seed)
        capacity = min(params.max_iterations or INITIAL_CAPACITY, INITIAL_CAPACITY) + 2  # grows as needed
        self.pos = np.zeros((capacity, 2))
        self.course = np.zeros(capacity)  # the course the ship holds at the node
        self.node_cost = np.zeros(capacity)
        self.length = np.zeros(capacity)  # sailed length from the root, m (time = length / speed)
        self.parent = np.full(capacity, -1, dtype=np.int64)
        self.curve = np.zeros((capacity, 5))  # the motion from the parent (steering.Curves rows)
        self.children: list[list[int]] = []
        self.n = 0
        self.goal_index = -1
        self.neighbours: Neighbours = GridNeighbours(params.step_m, lambda: self.pos[: self.n])
        self._add_root(root.course)
        self.best_cost = math.inf
        self._batch: np.ndarray = np.zeros((0, 2))
        self._goal_draws: np.ndarray = np.zeros(0, dtype=bool)
        self._cursor = 0
        self._batch_for_cost = math.inf

    # --- tree storage -------------------------------------------------------------------------
    def _grow(self) -> None:
        extra = len(self.pos)
        self.pos = np.vstack([self.pos, np.zeros((extra, 2))])
        for name in ("course", "node_cost", "length"):
            setattr(self, name, np.concatenate([getattr(self, name), np.zeros(extra)]))
        self.curve = np.vstack([self.curve, np.zeros((extra, 5))])
        self.parent = np.concatenate([self.parent, np.full(extra, -1, dtype=np.int64)])

    def _add_root(self, course: float) -> None:
        self.pos[0], self.course[0], self.length[0] = self.start, course, self.root_length
        self.children.append([])
        self.n = 1
        self.neighbours.add(0, self.start)  # the root is a candidate parent like any node

    def _add(self, point: np.ndarray, parent: int, motions: Motions, k: int, edge_cost: float) -> int:
        if self.n == len(self.pos):
            self._grow()
        i = self.n
        self.pos[i] = point
        self.parent[i] = parent
        self._set_motion(i, motions, k)
        self.node_cost[i] = self.node_cost[parent] + edge_cost
        self.length[i] = self.length[parent] + float(motions.length[k])
        self.children[parent].append(i)
        self.children.append([])
        self.n += 1
        return i

    def _set_motion(self, i: int, motions: Motions, k: int) -> None:
        self.curve[i] = motions.curves.rows[k]
        self.course[i] = motions.curves.end_course[k]

    def _curves_into(self, nodes: np.ndarray) -> Curves:
        """The motions from their parents into these nodes, as stored."""
        parents = self.parent[nodes]
        return Curves(self.pos[parents], self.course[parents], self.curve[nodes], self.motion.turning_radius)

    # --- sampling -----------------------------------------------------------------------------
    def _informed_region(self) -> Ellipse | None:
        diameter = self.objective.informed_diameter(self.best_cost) if self.params.informed else None
        return None if diameter is None else Ellipse.informed(self.start, self.goal, diameter)

    def _next_sample(self) -> np.ndarray:
        if self._cursor >= len(self._batch) or self.best_cost < self._batch_for_cost:
            self._batch = self.sampler.sample(self.params.batch_size, self.rng, self._informed_region())
            self._goal_draws = self.rng.random(len(self._batch)) < self.params.goal_bias
            self._batch_for_cost, self._cursor = self.best_cost, 0
        i = self._cursor
        self._cursor += 1
        return self.goal if self._goal_draws[i] and self.goal_index < 0 else self._batch[i]

    # --- queries ------------------------------------------------------------------------------
    def _radius(self) -> float:
        n, step = self.n, self.params.step_m
        return min(self.gamma * math.sqrt(math.log(n) / n), step) if n > 1 else step

    # --- costs and feasibility of candidate motions ---------------------------------------------
    def _costs(
        self, motions: Motions, base: np.ndarray, low: np.ndarray, limit: np.ndarray | float
    ) -> np.ndarray:
        """base + the objective cost of each motion whose lower bound `low` keeps it below limit;
        infinite for the others (and where the ship cannot reach the point this way: low is infinite)."""
        total = np.full(len(motions), math.inf)
        worth = np.flatnonzero(base + low < limit)
        if len(worth):
            total[worth] = base[worth] + self.objective.motion_costs(motions.select(worth))
        return total

    def _insert_best(self, point: np.ndarray, candidates: np.ndarray) -> int:
        """BestParent + InsertNode: the cheapest feasible parent among the candidates; -1 if none."""
        starts = self.pos[candidates]
        base = self.node_cost[candidates]
        if math.isfinite(self.best_cost):  # informed pruning, on the lower bound before any motion
            dist = np.hypot(*(point - starts).T)
            to_goal = self.objective.lower_bound(float(np.hypot(*(self.goal - point))))
            if (base + self.objective.lower_bound(dist)).min() + to_goal >= self.best_cost:
                return -1  # no better path can pass here
        motions = self.motion.to_points(starts, self.course[candidates], point_rows(point, len(candidates)))
        low, high = self.objective.motion_bounds(motions)
        best_high = float(np.min(base + high))
        if not math.isfinite(best_high):  # no candidate reaches the point
            return -1
        total, valid = self._cheapest_valid(motions, candidates, base, low, best_high)
        if not valid.any():
            return -1
        k = int(np.flatnonzero(valid)[total[valid].argmin()])
        return self._add(point, int(candidates[k]), motions, k, float(total[k] - base[k]))

    def _cheapest_valid(
        self, motions: Motions, candidates: np.ndarray, base: np.ndarray, low: np.ndarray, best_high: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """(cost to come through each candidate, whether its motion is valid), costed and checked only
        as far as needed: first the candidates whose lower bound is below the best upper bound; then,
        while the cheapest valid one costs more than that (the best bound was an invalid motion's), the
        candidates whose lower bound is below the cheapest valid cost. Never prunes a valid parent."""
        total, valid = np.full(len(candidates), math.inf), np.zeros(len(candidates), bool)
        unchecked = np.isfinite(low)
        limit = best_high + COST_TOLERANCE
        while True:
            batch = np.flatnonzero(unchecked & (base + low < limit))
            unchecked[batch] = False
            total[batch] = self._costs(motions.select(batch), base[batch], low[batch], math.inf)
            costed = batch[np.isfinite(total[batch])]
            valid[costed] = self.validator.valid(
                motions.select(costed), self.length[candidates[costed]] / self.speed
            )
            limit = float(np.min(total[valid], initial=math.inf)) + COST_TOLERANCE
            if not (unchecked & (base + low < limit)).any():
                return total, valid

    # --- rewiring -------------------------------------------------------------------------------
    def _subtree(self, root: int) -> list[int]:
        out, stack = [], list(self.children[root])
        while stack:
            j = stack.pop()
            out.append(j)
            stack.extend(self.children[j])
        return out

    def _subtree_clear_after_shift(self, sub: list[int], shift_m: float) -> bool:
        """Whether the motions into these nodes, sailed shift_m later along the track, stay clear of the targets."""
        if not sub or not self.validator.time_dependent or shift_m == 0.0:
            return True
        nodes = np.array(sub)
        motions = self.motion.sampled(self._curves_into(nodes))
        t0 = (self.length[self.parent[nodes]] + shift_m) / self.speed
        return bool(self.validator.clear_of_targets(motions, t0).all())

    def _motions_to_near(self, new: int, near: np.ndarray) -> Motions:
        """Motions from the new node to each near node: onto a node's own course when it has children."""
        k = len(near)
        start, course = point_rows(self.pos[new], k), np.full(k, self.course[new])
        leaves = np.array([not self.children[j] for j in near])
        to_point = self.motion.to_points(start, course, self.pos[near]).curves
        to_state = self.motion.to_states(start, course, self.pos[near], self.course[near]).curves
        rows = np.where(leaves[:, None], to_point.rows, to_state.rows)
        return self.motion.sampled(Curves(start, course, rows, self.motion.turning_radius))

    def _rewire(self, new: int, near: np.ndarray) -> None:
        """ReWire: near nodes reached more cheaply through `new`."""
        near = near[(near != self.parent[new]) & (near != 0) & (near != new)]
        # only nodes that could be cheaper through `new` on the lower bound are worth a motion
        dist = np.hypot(*(self.pos[near] - self.pos[new]).T)
        near = near[
            self.node_cost[new] + self.objective.lower_bound(dist) < self.node_cost[near] - COST_TOLERANCE
        ]
        if not len(near):
            return
        motions = self._motions_to_near(new, near)
        limit = self.node_cost[near] - COST_TOLERANCE
        base = np.full(len(near), self.node_cost[new])
        edge = (
            self._costs(motions, base, self.objective.motion_bounds(motions)[0], limit) - self.node_cost[new]
        )
        better = np.flatnonzero(self.node_cost[new] + edge < limit)
        if not len(better):
            return
        ok = self.validator.valid(motions.select(better), np.full(len(better), self.length[new] / self.speed))
        for k in better[ok]:
            j = int(near[k])
            # an earlier rewire of this loop may have made j cheaper (j in its subtree): check again
            if self.node_cost[new] + edge[k] >= self.node_cost[j] - COST_TOLERANCE:
                continue
            sub = self._subtree(j)
            shift = self.length[new] + float(motions.length[k]) - self.length[j]
            if self._subtree_clear_after_shift(sub, shift):
                self._reparent(j, new, motions, int(k), float(edge[k]), sub, shift)

    def _reparent(
        self, j: int, new: int, motions: Motions, k: int, edge: float, sub: list[int], shift: float
    ) -> None:
        self.children[self.parent[j]].remove(j)
        self.children[new].append(j)
        self.parent[j] = new
        self._set_motion(j, motions, k)
        moved = np.array([j, *sub])
        self.node_cost[moved] += self.node_cost[new] + edge - self.node_cost[j]
        self.length[moved] += shift

    # --- guides -------------------------------------------------------------------------------
    def adopt_guide(self, guide: np.ndarray, deadline: float | None = None) -> int:
        """Sail a guide polyline (from the root's position to the goal) as motions of the ship and add
        them to the tree: from the root, each time the farthest via point that one valid motion
        reaches (onto the guide's course there, or on any course) at no more than the guide's own
        cost plus GUIDE_COST_SLACK. Where no motion is valid (a bend too tight to turn, a target in
        the way) it backs up and tries the next-best motion of the node before, at most
        GUIDE_BACKTRACKS times. A guide that does not reach the goal leaves the tree as it was: its
        nodes would be a dead end that draws the samples' nearest nodes. Returns the nodes added."""
        via = ViaPoints(np.asarray(guide, float), self.params.step_m, self.motion, self.objective)
        last, before, backtracks = len(via.points) - 1, self.n, 0
        stack: list[tuple[int, int, list | None]] = [(0, 0, None)]  # (node, via index, options left)
        while stack and (deadline is None or time.perf_counter() < deadline):
            node, at, options = stack[-1]
            if options is None:
                options = via.options(
                    at, self.pos[node], self.course[node], self.length[node] / self.speed, self.validator
                )
                stack[-1] = (node, at, options)
            if not options:
                stack.pop()
                backtracks += 1
                if backtracks > GUIDE_BACKTRACKS:
                    break
                continue
            at, motions, k, cost = options.pop(0)
            if at == last:
                self._reach_goal(node, motions, k, cost)
                return self.n - before
            new = self._add(via.points[at], node, motions, k, cost)
            self.neighbours.add(new, via.points[at])
            stack.append((new, at, None))
        self._remove_from(before)
        return 0

    def _remove_from(self, first: int) -> None:
        """Remove the nodes from index `first` on (all added after it, none of them the goal)."""
        for i in range(first, self.n):
            self.neighbours.remove(i, self.pos[i])
            parent = int(self.parent[i])
            if parent < first:
                self.children[parent].remove(i)
        del self.children[first:]
        self.n = first

    def _reach_goal(self, node: int, motions: Motions, k: int, cost: float) -> None:
        """The goal reached from a node by motion k: a new goal node, or the goal moved onto it if cheaper."""
        if self.goal_index < 0:
            self.goal_index = self._add(self.goal, node, motions, k, cost)
            return
        goal = self.goal_index
        if self.node_cost[node] + cost < self.node_cost[goal] - COST_TOLERANCE:
            shift = self.length[node] + float(motions.length[k]) - self.length[goal]
            self._reparent(goal, node, motions, k, cost, [], shift)

    # --- the loop -------------------------------------------------------------------------------
    def _toward(self, nearest: int, sample: np.ndarray) -> np.ndarray | None:
        """ExtendTowards: one step along the nearest node's own motion to the sample (a point it can
        reach, whatever its course), or the sample itself when it is within a step."""
        curve = self.motion.to_points(
            self.pos[nearest : nearest + 1], self.course[nearest : nearest + 1], sample
        ).curves
        length = float(curve.length[0])
        if not math.isfinite(length) or length <= 1e-9:
            return None
        return sample if length <= self.params.step_m else curve.at(np.array([self.params.step_m]))[0]

    def _extend(self, sample: np.ndarray, nearest: int) -> int:
        """ExtendTowards + Feasible + Near + BestParent + InsertNode + ReWire; the new node or -1."""
        step = self.params.step_m
        new_point = self._toward(nearest, sample)
        if new_point is None:
            return -1
        to_goal = float(np.hypot(*(new_point - self.goal)))
        if to_goal <= 1e-9 and self.goal_index >= 0:
            return -1
        near = self.neighbours.near(new_point, self._radius())  # never the goal node: it is not added
        candidates = near if nearest in near.tolist() else np.append(near, nearest)  # list: no ufunc call
        new = self._insert_best(new_point, candidates)
        if new < 0:
            return -1
        if to_goal <= 1e-9:
            self.goal_index = new
            return new
        self.neighbours.add(new, new_point)
        if self.goal_index >= 0 and to_goal <= self._radius():
            near = np.append(near, self.goal_index)
        self._rewire(new, near)
        if self.goal_index < 0 and to_goal <= GOAL_REACH_STEPS * step:
            self.goal_index = self._insert_best(
                self.goal, np.union1d(self.neighbours.near(self.goal, step), [new])
            )
        return new

    def _note_best(self, t_start: float, trace: list[tuple[float, float]]) -> None:
        if self.goal_index >= 0 and self.node_cost[self.goal_index] < self.best_cost - COST_TOLERANCE:
            self.best_cost = float(self.node_cost[self.goal_index])
            trace.append((time.perf_counter() - t_start, self.best_cost))

    def run(
        self,
        deadline: float | None = None,
        guides: Sequence[Callable[[], np.ndarray | None]] = (),
        started_at: float | None = None,
        stop: Callable[[int, float], bool] | None = None,
        relaxations: Sequence[tuple[float, MotionValidator]] = (),
    ) -> SearchResult:
        """Search until the iteration cap or the time budget; `deadline` (a time.perf_counter() value)
        ends it earlier, so a caller can count its own set-up against the budget. `guides`: makers of
        guide polylines, sailed into the tree (adopt_guide) in turn until one reaches the goal, before
        the first iteration.
        `started_at` (a time.perf_counter() value, default now): when the budget and the trace start.
        `stop(iterations, best cost)`, asked where the deadline is checked, ends it when it returns True
        (a cancel).
        `relaxations`: (share, validator) in order, each looser than the one before (it accepts every
        motion the earlier one does): while no path is found, once `share` of the iterations or of the
        time is spent the search goes on under that validator (and sails the guides in again)."""
        params = self.params
        t_start = time.perf_counter() if started_at is None else started_at
        deadline = min(
            deadline if deadline is not None else math.inf,
            t_start + params.time_budget_s if params.time_budget_s else math.inf,
        )
        max_iterations = params.max_iterations or math.inf
        trace: list[tuple[float, float]] = []
        self._adopt_guides(guides, deadline, t_start, trace)
        relaxations, relaxed = list(relaxations), 0
        iterations = 0
        while (
            iterations < max_iterations
            and time.perf_counter() < deadline
            and not (stop is not None and stop(iterations, self.best_cost))
        ):
            if relaxations and self.goal_index < 0:
                spent = max(
                    iterations / max_iterations, (time.perf_counter() - t_start) / (deadline - t_start)
                )
                if spent >= relaxations[0][0]:  # the tree is valid under the looser validator too
                    self.validator, relaxed = relaxations.pop(0)[1], relaxed + 1
                    self._adopt_guides(guides, deadline, t_start, trace)
            iterations += 1
            sample = self._next_sample()
            new = self._extend(sample, self.neighbours.nearest(sample, self.goal_index))
            # a goal-biased sample is followed step by step while the way is free (RRT-Connect's
            # greedy extension); every step is a regular RRT* insertion with BestParent and ReWire
            while sample is self.goal and new >= 0 and self.goal_index < 0 and time.perf_counter() < deadline:
                new = self._extend(self.goal, new)
            self._note_best(t_start, trace)
        return SearchResult(
            path=self._path(),
            cost=self.best_cost,
            iterations=iterations,
            nodes=self.n,
            planning_time_s=time.perf_counter() - t_start,
            first_solution_s=trace[0][0] if trace else None,
            trace=trace,
            tree_positions=self.pos[: self.n].copy(),
            tree_parents=self.parent[: self.n].copy(),
            relaxed=relaxed,
        )

    def _adopt_guides(self, guides: Sequence[Callable[[], np.ndarray | None]], deadline: float, t_start: float,
                      trace: list[tuple[float, float]]) -> None:  # fmt: skip
        for make_guide in guides:
            if self.goal_index >= 0 or time.perf_counter() >= deadline:
                break
            guide = make_guide()
            if guide is not None:
                self.adopt_guide(guide, deadline)
                self._note_best(t_start, trace)

    def _path(self) -> TreePath | None:
        if self.goal_index < 0:
            return None
        nodes, i = [], self.goal_index
        while i >= 0:
            nodes.append(i)
            i = int(self.parent[i])
        nodes = np.array(nodes[::-1])
        return TreePath(
            self.pos[nodes].copy(), self.course[nodes].copy(), self._curves_into(nodes[1:]), self.root_length
        )
