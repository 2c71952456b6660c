"""The grounding-aware RRT* search (the paper's Algorithm 1) with informed sampling.

Sample -> NearestNode -> ExtendTowards -> Feasible -> Near -> BestParent -> InsertNode -> ReWire,
anytime: it keeps the best path to the goal and stops at a time budget or an iteration cap (with
an iteration cap only, a seed gives an identical result). Samples are drawn in batches; nearest and
near queries use a uniform grid hash with cells of one step; the Near set is checked in one
vectorised call. Once a path of cost c_best exists, samples are restricted to the ellipse with foci
start and goal and transverse diameter c_best / w2 (Gammell et al. 2014): since (1 - F) >= 0 every
path costs at least w2 * length, so no better path leaves it.

Nodes carry the time the own ship reaches them (path length / speed), because the target domains
and passing sides are time-dependent; a rewire shifts a whole subtree in time, so it is accepted only
when that subtree stays clear of the targets. The turn at a node is checked against the legs on
both sides (see feasibility.py).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from garrt_planner.encounter.kinematics import wrap_angle
from garrt_planner.search.motion_validator import Feasibility, wheel_over_distance
from garrt_planner.search.objective import PathCost

# Cost of one accepted sample, from docs/performance-notes.md, used to choose the informed sampler.
TRIANGULATION_SAMPLE_S = 0.07e-6  # area-weighted triangle + barycentric draw
POINT_IN_WATER_TEST_S = 0.5e-6  # vectorised shapely.contains_xy per point
BRUTE_FORCE_NODES = 256  # below this many nodes a numpy scan beats the grid's rings
NEAREST_RINGS = 1  # grid rings searched before falling back to a full scan
# A new node this many steps from the goal tries a direct leg to it: a turn onto the goal needs a leg
# long enough for its wheel-over, which nodes within one step rarely have.
GOAL_REACH_STEPS = 3.0


def rrt_star_gamma(area_m2: float) -> float:
    """Karaman & Frazzoli (2011) bound for d = 2: gamma > 2 (1 + 1/d)^(1/d) (mu(X_free) / zeta_d)^(1/d)."""
    return 2.0 * math.sqrt(1.5) * math.sqrt(area_m2 / math.pi) * 1.0001


@dataclass(frozen=True)
class SearchParameters:
    step_m: float = 300.0
    time_budget_s: float | None = 1.0
    max_iterations: int | None = 20000
    seed: int = 1
    goal_bias: float = 0.05
    gamma_m: float | None = None  # None: rrt_star_gamma(navigable area)
    informed: bool = True
    batch_size: int = 256


@dataclass
class SearchResult:
    path: np.ndarray | None  # (k, 2) [east, north] start .. goal, None when the goal was not reached
    cost: float
    iterations: int
    nodes: int
    planning_time_s: float
    first_solution_s: float | None
    trace: list[tuple[float, float]] = field(default_factory=list)  # (seconds, best cost) at each improvement
    tree_positions: np.ndarray | None = None
    tree_parents: np.ndarray | None = None


def _rows(point: np.ndarray, k: int) -> np.ndarray:
    """k copies of a point as a (k, 2) array (cheaper than np.broadcast_to on small arrays)."""
    out = np.empty((k, 2))
    out[:] = point
    return out


class _GridIndex:
    """Uniform grid hash of node indices; cells one step wide, so a Near ball spans 3 x 3 cells."""

    def __init__(self, cell: float) -> None:
        self.cell = cell
        self.cells: dict[tuple[int, int], list[int]] = {}

    def key(self, x: float, y: float) -> tuple[int, int]:
        return math.floor(x / self.cell), math.floor(y / self.cell)

    def insert(self, index: int, x: float, y: float) -> None:
        self.cells.setdefault(self.key(x, y), []).append(index)

    def ring(self, ix: int, iy: int, k: int) -> list[int]:
        out: list[int] = []
        get = self.cells.get
        if k == 0:
            return list(get((ix, iy), ()))
        for dx in range(-k, k + 1):
            for dy in (-k, k) if abs(dx) < k else range(-k, k + 1):
                out.extend(get((ix + dx, iy + dy), ()))
        return out

    def block(self, x: float, y: float) -> list[int]:
        ix, iy = self.key(x, y)
        return self.ring(ix, iy, 0) + self.ring(ix, iy, 1)


class RRTStar:
    """One search from the own ship's position to a goal point."""

    def __init__(
        self,
        feasibility: Feasibility,
        cost: PathCost,
        sampler,
        goal: tuple[float, float],
        params: SearchParameters,
    ) -> None:
        self.feasibility, self.cost, self.sampler, self.params = feasibility, cost, sampler, params
        own = feasibility.own_ship
        self.start = np.array([own.east, own.north], float)
        self.goal = np.array(goal, float)
        self.speed, self.radius_turn = own.speed, own.turning_radius
        self.gamma = params.gamma_m or rrt_star_gamma(feasibility.area.area_m2)
        self.rng = np.random.default_rng(params.seed)
        capacity = (params.max_iterations or 20000) + 2
        self.pos = np.zeros((capacity, 2))
        self.node_cost = np.zeros(capacity)
        self.length = np.zeros(capacity)  # path length from the start, m (time = length / speed)
        self.parent = np.full(capacity, -1, dtype=np.int64)
        self.heading_in = np.zeros(capacity)  # course of the incoming edge (root: current course)
        self.room = np.zeros(capacity)  # incoming leg length left for the wheel-over at this node
        self.children: list[list[int]] = []
        self.n = 0
        self.goal_index = -1
        self.grid = _GridIndex(params.step_m)
        self._block: tuple = (None, -1, None, None)  # (point, nodes, indices, squared distances)
        self._add(self.start, -1, 0.0, own.course, math.inf)
        self.grid.insert(0, self.start[0], self.start[1])  # the root is a candidate parent like any node
        self.best_cost = math.inf
        self._batch: np.ndarray = np.zeros((0, 2))
        self._goal_draws: np.ndarray = np.zeros(0, dtype=bool)
        self._cursor = 0
        self._batch_for_cost = math.inf
        self._water_area = feasibility.area.area_m2
        # a rejection sampler pays a water test per drawn point, the triangulation none
        acceptance = getattr(sampler, "acceptance", None)
        self._base_sample_s = POINT_IN_WATER_TEST_S / acceptance if acceptance else TRIANGULATION_SAMPLE_S

    # --- tree storage -------------------------------------------------------------------------
    def _grow(self) -> None:
        extra = len(self.pos)
        self.pos = np.vstack([self.pos, np.zeros((extra, 2))])
        for name in ("node_cost", "length", "heading_in", "room"):
            setattr(self, name, np.concatenate([getattr(self, name), np.zeros(extra)]))
        self.parent = np.concatenate([self.parent, np.full(extra, -1, dtype=np.int64)])

    def _add(self, point: np.ndarray, parent: int, edge_cost: float, heading: float, room: float) -> int:
        if self.n == len(self.pos):
            self._grow()
        i = self.n
        self.pos[i] = point
        self.parent[i] = parent
        self.heading_in[i] = heading
        self.room[i] = room
        if parent >= 0:
            self.node_cost[i] = self.node_cost[parent] + edge_cost
            self.length[i] = self.length[parent] + float(np.hypot(*(point - self.pos[parent])))
            self.children[parent].append(i)
        self.children.append([])
        self.n += 1
        return i

    # --- sampling -----------------------------------------------------------------------------
    def _ellipse(self) -> tuple[np.ndarray, float, float, float] | None:
        if not (self.params.informed and math.isfinite(self.best_cost) and self.cost.w2 > 0.0):
            return None
        a = 0.5 * self.best_cost / self.cost.w2
        half_focal = 0.5 * float(np.hypot(*(self.goal - self.start)))
        b = math.sqrt(max(a * a - half_focal * half_focal, 0.0))
        d = self.goal - self.start
        return 0.5 * (self.start + self.goal), a, b, math.atan2(d[1], d[0])

    def _informed_samples(self, n: int) -> np.ndarray:
        centre, a, b, angle = self._ellipse()
        rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
        from_ellipse = POINT_IN_WATER_TEST_S * math.pi * a * b < self._base_sample_s * self._water_area
        out, have = [], 0
        for _ in range(64):  # the ellipse holds the current path, so the region is never empty
            if from_ellipse:
                r, phi = np.sqrt(self.rng.random(4 * n)), 2.0 * math.pi * self.rng.random(4 * n)
                pts = centre + (np.column_stack([a * r * np.cos(phi), b * r * np.sin(phi)]) @ rot.T)
                pts = pts[self.feasibility.area.contains(pts[:, 0], pts[:, 1])]
            else:
                pts = self.sampler.sample(4 * n, self.rng)
                local = (pts - centre) @ rot
                pts = pts[(local[:, 0] / a) ** 2 + (local[:, 1] / max(b, 1e-9)) ** 2 <= 1.0]
            out.append(pts)
            have += len(pts)
            if have >= n:
                break
        pts = np.vstack(out)
        return pts[:n] if len(pts) else self.sampler.sample(n, self.rng)

    def _next_sample(self) -> np.ndarray:
        if self._cursor >= len(self._batch) or self.best_cost < self._batch_for_cost:
            n = self.params.batch_size
            informed = self._ellipse() is not None
            self._batch = self._informed_samples(n) if informed else self.sampler.sample(n, self.rng)
            self._goal_draws = self.rng.random(len(self._batch)) < self.params.goal_bias
            self._batch_for_cost, self._cursor = self.best_cost, 0
        i = self._cursor
        self._cursor += 1
        return self.goal if self._goal_draws[i] and self.goal_index < 0 else self._batch[i]

    # --- queries ------------------------------------------------------------------------------
    def _nearest(self, p: np.ndarray) -> int:
        if self.n > BRUTE_FORCE_NODES:
            ix, iy = self.grid.key(p[0], p[1])
            candidates: list[int] = self.grid.ring(ix, iy, 0)
            for k in range(1, NEAREST_RINGS + 1):
                candidates += self.grid.ring(ix, iy, k)
                if candidates:
                    idx = np.array(candidates)
                    d = self.pos[idx] - p
                    d *= d
                    d2 = d[:, 0] + d[:, 1]
                    if k == 1:  # the 3 x 3 block of p: Near reuses it when p is not moved
                        self._block = (p, self.n, idx, d2)
                    j = int(d2.argmin())
                    if d2[j] <= (k * self.grid.cell) ** 2:
                        return int(idx[j])
        d = self.pos[: self.n] - p
        d *= d
        d2 = d[:, 0] + d[:, 1]
        if self.goal_index >= 0:
            d2[self.goal_index] = math.inf
        return int(d2.argmin())

    def _near(self, p: np.ndarray, radius: float) -> np.ndarray:
        point, n, idx, d2 = self._block
        if not (p is point and n == self.n):
            idx = np.array(self.grid.block(p[0], p[1]), dtype=np.int64)
            if not len(idx):
                return idx
            d = self.pos[idx] - p
            d *= d
            d2 = d[:, 0] + d[:, 1]
        return idx[d2 <= radius * radius]

    def _radius(self) -> float:
        n = self.n
        return (
            min(self.gamma * math.sqrt(math.log(n) / n), self.params.step_m) if n > 1 else self.params.step_m
        )

    # --- feasibility of candidate edges ---------------------------------------------------------
    def _edges_from(
        self, parents: np.ndarray, point: np.ndarray, starts: np.ndarray, d: np.ndarray, dist: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Feasibility of parents -> point for a point without children; also heading and room.
        starts = pos[parents], d = point - starts and dist = |d|, which BestParent has computed."""
        heading = np.arctan2(d[:, 0], d[:, 1])
        wheel_over = wheel_over_distance(self.radius_turn, wrap_angle(heading - self.heading_in[parents]))
        ok = (self.room[parents] >= wheel_over) & (dist >= wheel_over) & (dist > 0.0)
        if ok.any():
            sel = np.flatnonzero(ok)
            t0 = self.length[parents[sel]] / self.speed
            ok[sel] = self.feasibility.edges(
                starts[sel], _rows(point, len(sel)), t0, t0 + dist[sel] / self.speed
            )
        return ok, heading, dist - wheel_over

    def _subtree(self, root: int) -> list[int]:
        out, stack = [], list(self.children[root])
        while stack:
            j = stack.pop()
            out.append(j)
            stack.extend(self.children[j])
        return out

    def _try_rewire(
        self, new: int, j: int, edge_cost: float, heading: float, room: float, dist: float
    ) -> bool:
        """Make `new` the parent of j over an edge of this cost, course and length, if j's subtree allows."""
        kids = self.children[j]
        kid_room = None
        if kids:
            # The turn at j onto each child's leg changes with j's new incoming course: it must fit in
            # j's new incoming leg, and what it leaves of each child's leg must still hold the turn
            # at that child onto the grandchildren's legs.
            kid_turn = wheel_over_distance(self.radius_turn, wrap_angle(self.heading_in[kids] - heading))
            if room < kid_turn.max():
                return False
            kid_room = np.hypot(*(self.pos[kids] - self.pos[j]).T) - kid_turn
            if (kid_room < [self._turn_needed(k) for k in kids]).any():
                return False
        sub = self._subtree(j)
        new_length = self.length[new] + dist
        shift = new_length - self.length[j]
        if sub and self.feasibility.time_dependent:
            sub_idx = np.array(sub)
            par = self.parent[sub_idx]
            t0 = (self.length[par] + shift) / self.speed
            t1 = (self.length[sub_idx] + shift) / self.speed
            if not self.feasibility.clear_of_targets(self.pos[par], self.pos[sub_idx], t0, t1).all():
                return False
        self.children[self.parent[j]].remove(j)
        self.children[new].append(j)
        self.parent[j], self.heading_in[j], self.room[j] = new, heading, room
        if kid_room is not None:
            self.room[kids] = kid_room
        moved = np.array([j, *sub])
        self.node_cost[moved] += self.node_cost[new] + edge_cost - self.node_cost[j]
        self.length[moved] += shift
        return True

    def _turn_needed(self, k: int) -> float:
        """The largest wheel-over distance of the turns at node k onto its children's legs."""
        grandkids = self.children[k]
        if not grandkids:
            return 0.0
        turns = wheel_over_distance(
            self.radius_turn, wrap_angle(self.heading_in[grandkids] - self.heading_in[k])
        )
        return float(turns.max())

    def _rewire(self, new: int, near: np.ndarray, edge: np.ndarray) -> None:
        """ReWire: near nodes reached more cheaply through `new`; `edge` holds the edge costs to them
        (the same segments as BestParent's, as the cost of an edge does not depend on its direction)."""
        p = self.pos[new]
        better = (self.node_cost[new] + edge < self.node_cost[near] - 1e-9) & (near != self.parent[new])
        if not better.any():
            return
        cand, edge = near[better], edge[better]
        d = self.pos[cand] - p
        dist = np.hypot(d[:, 0], d[:, 1])
        heading = np.arctan2(d[:, 0], d[:, 1])
        wheel_over = wheel_over_distance(self.radius_turn, wrap_angle(heading - self.heading_in[new]))
        ok = (self.room[new] >= wheel_over) & (dist >= wheel_over)
        if ok.any():
            sel = np.flatnonzero(ok)
            t0 = np.full(len(sel), self.length[new] / self.speed)
            ends = self.pos[cand[sel]]
            ok[sel] = self.feasibility.edges(_rows(p, len(ends)), ends, t0, t0 + dist[sel] / self.speed)
        for k in np.flatnonzero(ok):
            room = float(dist[k] - wheel_over[k])
            self._try_rewire(new, int(cand[k]), float(edge[k]), float(heading[k]), room, float(dist[k]))

    def _insert_best(self, point: np.ndarray, candidates: np.ndarray) -> tuple[int, np.ndarray | None]:
        """BestParent + InsertNode: the cheapest feasible parent among the candidates (-1 if none),
        and the edge costs from all candidates (None when pruned before they were computed)."""
        starts = self.pos[candidates]
        d = point - starts
        dist = np.hypot(d[:, 0], d[:, 1])
        base = self.node_cost[candidates]
        if math.isfinite(self.best_cost):  # informed pruning, on the lower bound before exact costs
            to_goal = self.cost.lower_bound(float(np.hypot(*(self.goal - point))))
            if (base + self.cost.lower_bound(dist)).min() + to_goal >= self.best_cost:
                return -1, None  # no better path can pass here
        edge = self.cost.edge_costs(starts, _rows(point, len(candidates)))
        total = base + edge
        ok, heading, room = self._edges_from(candidates, point, starts, d, dist)
        if not ok.any():
            return -1, edge
        k = int(np.flatnonzero(ok)[total[ok].argmin()])
        return self._add(point, int(candidates[k]), float(edge[k]), float(heading[k]), float(room[k])), edge

    # --- the loop -------------------------------------------------------------------------------
    def _extend(self, sample: np.ndarray, nearest: int) -> int:
        """ExtendTowards + Feasible + Near + BestParent + InsertNode + ReWire; the new node or -1."""
        step = self.params.step_m
        d = sample - self.pos[nearest]
        dist = float(np.hypot(d[0], d[1]))
        if dist <= 1e-9:
            return -1
        new_point = sample if dist <= step else self.pos[nearest] + d * (step / dist)
        to_goal = float(np.hypot(*(new_point - self.goal)))
        if to_goal <= 1e-9 and self.goal_index >= 0:
            return -1
        near = self._near(new_point, self._radius())  # the grid never holds the goal node
        candidates = near if nearest in near.tolist() else np.append(near, nearest)  # list: no ufunc call
        new, edge = self._insert_best(new_point, candidates)
        if new < 0:
            return -1
        if to_goal <= 1e-9:
            self.goal_index = new
            return new
        self.grid.insert(new, new_point[0], new_point[1])
        edge = edge[: len(near)]  # candidates start with the near nodes
        if self.goal_index >= 0 and to_goal <= self._radius():
            near = np.append(near, self.goal_index)
            edge = np.append(edge, self.cost.edge_costs(new_point, self.goal))
        self._rewire(new, near, edge)
        if self.goal_index < 0 and to_goal <= GOAL_REACH_STEPS * step:
            self.goal_index, _ = self._insert_best(self.goal, np.union1d(self._near(self.goal, step), [new]))
        return new

    def run(
        self, deadline: float | None = None, stop: Callable[[int, float], bool] | None = None
    ) -> SearchResult:
        """Search until the iteration cap or the time budget; `deadline` (a time.perf_counter() value)
        ends it earlier, so a caller can count its own set-up against the budget. `stop(iterations,
        best cost)`, asked where the deadline is checked, ends it when it returns True (a cancel)."""
        params = self.params
        t_start = time.perf_counter()
        deadline = min(
            deadline if deadline is not None else math.inf,
            t_start + params.time_budget_s if params.time_budget_s else math.inf,
        )
        max_iterations = params.max_iterations or math.inf
        first_solution, trace, iterations = None, [], 0
        while (
            iterations < max_iterations
            and time.perf_counter() < deadline
            and not (stop is not None and stop(iterations, self.best_cost))
        ):
            iterations += 1
            sample = self._next_sample()
            new = self._extend(sample, self._nearest(sample))
            # a goal-biased sample is followed step by step while the way is free (RRT-Connect's
            # greedy extension); every step is a regular RRT* insertion with BestParent and ReWire
            while sample is self.goal and new >= 0 and self.goal_index < 0 and time.perf_counter() < deadline:
                new = self._extend(self.goal, new)
            if self.goal_index >= 0 and self.node_cost[self.goal_index] < self.best_cost - 1e-9:
                self.best_cost = float(self.node_cost[self.goal_index])
                elapsed = time.perf_counter() - t_start
                first_solution = elapsed if first_solution is None else first_solution
                trace.append((elapsed, self.best_cost))
        return SearchResult(
            path=self._path(),
            cost=self.best_cost,
            iterations=iterations,
            nodes=self.n,
            planning_time_s=time.perf_counter() - t_start,
            first_solution_s=first_solution,
            trace=trace,
            tree_positions=self.pos[: self.n].copy(),
            tree_parents=self.parent[: self.n].copy(),
        )

    def _path(self) -> np.ndarray | None:
        if self.goal_index < 0:
            return None
        out, i = [], self.goal_index
        while i >= 0:
            out.append(self.pos[i])
            i = int(self.parent[i])
        return np.array(out[::-1])
