"""What a search is given and what it gives back: its parameters, the state the tree grows from, the
path it found and the result of a run."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from garrt_planner.search.steering import Curves


@dataclass(frozen=True)
class SearchParameters:
    step_m: float = 300.0
    time_budget_s: float | None = 1.0
    max_iterations: int | None = 20000
    seed: int = 1
    goal_bias: float = 0.05
    gamma_m: float | None = None  # None: rrt_star.rrt_star_gamma(navigable area)
    informed: bool = True
    batch_size: int = 256


@dataclass(frozen=True)
class Root:
    """The state the tree grows from: where the ship is free to turn, and how far it has sailed to get there."""

    position: np.ndarray  # [east, north]
    course: float
    length_m: float = 0.0  # sailed from the own ship's position at t = 0


@dataclass(frozen=True)
class TreePath:
    """A path of the tree: its states and the curves between them (curve i from state i to i + 1)."""

    positions: np.ndarray  # (k, 2) [east, north], the root first, the goal last
    courses: np.ndarray  # (k,) course at each state
    curves: Curves  # k - 1 curves
    start_length_m: float = 0.0  # sailed before the root


@dataclass
class SearchResult:
    path: TreePath | None  # None when the goal was not reached
    cost: float
    iterations: int
    nodes: int
    planning_time_s: float
    first_solution_s: float | None
    trace: list[tuple[float, float]] = field(default_factory=list)  # (seconds, best cost) at each improvement
    tree_positions: np.ndarray | None = None
    tree_parents: np.ndarray | None = None
    relaxed: int = 0  # how many of the run's relaxations were taken
