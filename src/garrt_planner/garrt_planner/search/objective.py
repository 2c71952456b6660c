"""The planning objective c(sigma) = w1 * integral of (1 - F) ds + w2 * length (the paper's cost), as terms.

F is the normalised kernel density of historical AIS positions (max 1), so (1 - F) is the
discomfort of sailing where few vessels of this draught have sailed. Both terms are integrals over
the arc length of the track the ship sails (turns included), so the cost is additive over motions, as
RRT* needs. Each term also gives an admissible lower bound of its cost over a straight-line
distance: the length term w2 * d, the density term 0 (1 - F may be 0 everywhere). Their sum bounds
every path from below, and the set of points through which a path could still beat a cost c_best is
the ellipse with foci start and goal and transverse diameter c_best / (sum of the bounds' rates):
the informed set of Gammell et al. (2014).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from garrt_planner.search.motion_validator import Motions

COST_TOLERANCE = 1e-9  # costs closer than this are the same cost


class DensityField(Protocol):
    """What the density term needs of a grid (garrt_planner.density.grid.DensityGrid provides it):
    F at cell centres north0 + i * resolution_m, east0 + j * resolution_m, bilinear between them."""

    values: np.ndarray  # (rows, cols)
    north0: float
    east0: float
    resolution_m: float


class Term(Protocol):
    """One additive term of the objective."""

    def motion_costs(self, motions: Motions) -> np.ndarray: ...

    def motion_bounds(self, motions: Motions) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of motion_costs, cheaper than the costs (for motions whose curve
        exists: Objective makes the others infinite)."""
        ...

    @property
    def bound_rate(self) -> float:
        """The term's admissible lower bound per metre of straight-line distance."""
        ...


@dataclass(frozen=True)
class LengthTerm:
    """w2 * length of the swept track."""

    weight: float

    def motion_costs(self, motions: Motions) -> np.ndarray:
        return self.weight * motions.length

    def motion_bounds(self, motions: Motions) -> tuple[np.ndarray, np.ndarray]:
        cost = self.motion_costs(motions)
        return cost, cost

    @property
    def bound_rate(self) -> float:
        return self.weight


@dataclass(frozen=True)
class DensityTerm:
    """w1 * integral of (1 - F) along the track, F sampled at most half a grid cell apart (trapezoid rule)."""

    weight: float
    density: DensityField

    def __post_init__(self) -> None:  # the grid as the compiled integral reads it, once
        object.__setattr__(self, "_values", np.ascontiguousarray(self.density.values, dtype=np.float64))

    def motion_costs(self, motions: Motions) -> np.ndarray:
        grid = self.density
        return self.weight * motions.curves.discomfort(
            self._values, grid.north0, grid.east0, grid.resolution_m
        )

    def motion_bounds(self, motions: Motions) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros(len(motions.length)), self.weight * motions.length  # 0 <= 1 - F <= 1

    @property
    def bound_rate(self) -> float:
        return 0.0


@dataclass(frozen=True)
class Objective:
    """The sum of its terms."""

    terms: tuple[Term, ...]

    def motion_costs(self, motions: Motions) -> np.ndarray:
        cost = self.terms[0].motion_costs(motions)
        for term in self.terms[1:]:
            cost = cost + term.motion_costs(motions)
        return cost

    def motion_bounds(self, motions: Motions) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of motion_costs, cheaper than the costs; infinite for a motion whose
        curve does not exist (whatever the weights)."""
        low, high = self.terms[0].motion_bounds(motions)
        for term in self.terms[1:]:
            lo, hi = term.motion_bounds(motions)
            low, high = low + lo, high + hi
        missing = ~np.isfinite(motions.length)
        return np.where(missing, np.inf, low), np.where(missing, np.inf, high)

    @property
    def bound_rate(self) -> float:
        return sum(term.bound_rate for term in self.terms)

    def lower_bound(self, distance: np.ndarray | float) -> np.ndarray | float:
        """An admissible lower bound of the cost of any track between points this far apart."""
        return self.bound_rate * np.asarray(distance)

    def informed_diameter(self, best_cost: float) -> float | None:
        """Transverse diameter of the informed ellipse for a path of this cost; None when unbounded."""
        rate = self.bound_rate
        return best_cost / rate if rate > 0.0 and math.isfinite(best_cost) else None

    @property
    def uses_density(self) -> bool:
        return any(isinstance(term, DensityTerm) for term in self.terms)


def grounding_aware_objective(w1: float, w2: float, density: DensityField | None) -> Objective:
    """The paper's cost: the density term (when there is a density and w1 > 0) plus the length term."""
    for name, value in (("w1", w1), ("w2", w2)):
        if not (math.isfinite(value) and value >= 0.0):
            raise ValueError(f"cost weight {name} must be finite and >= 0, got {value}")
    if w1 == 0.0 and w2 == 0.0:
        raise ValueError("cost weights w1 and w2 are both 0: every path would cost nothing")
    terms: list[Term] = []
    if density is not None and w1 > 0.0:
        terms.append(DensityTerm(w1, density))
    if w2 > 0.0:
        terms.append(LengthTerm(w2))
    if not terms:
        raise ValueError("w2 = 0 and no density for w1: every path would cost nothing")
    return Objective(tuple(terms))
