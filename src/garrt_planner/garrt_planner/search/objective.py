"""The grounding-aware cost c(sigma) = w1 * integral of (1 - F) ds + w2 * length (the paper's eq. for c).

F is the normalised kernel density of historical AIS positions (max 1), so (1 - F) is the
discomfort of sailing where few vessels of this draught have sailed. The integral over arc length
makes the cost additive over edges, as RRT* needs. Without a density, or with w1 = 0, the cost is
w2 * length. Because (1 - F) >= 0, every path costs at least w2 * its length: the admissible
heuristic behind informed sampling.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


class DensityField(Protocol):
    """What the cost needs of a density grid (garrt_planner.density.grid.DensityGrid provides it)."""

    def edge_costs(self, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
        """Integral of (1 - F) ds along each segment, metres."""
        ...


@dataclass(frozen=True)
class PathCost:
    w1: float = 1.0
    w2: float = 1.0
    density: DensityField | None = None

    def __post_init__(self) -> None:
        for name in ("w1", "w2"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0.0):
                raise ValueError(f"cost weight {name} must be finite and >= 0, got {value}")
        if self.w1 == 0.0 and self.w2 == 0.0:
            raise ValueError("cost weights w1 and w2 are both 0: every path would cost nothing")

    @property
    def uses_density(self) -> bool:
        """False when w1 has no effect (no density or w1 = 0)."""
        return self.density is not None and self.w1 > 0.0

    def edge_costs(self, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
        # np.atleast_2d costs more than these checks on the planner's hot path
        starts, ends = np.asarray(starts), np.asarray(ends)
        starts = starts[None] if starts.ndim == 1 else starts
        ends = ends[None] if ends.ndim == 1 else ends
        lengths = np.hypot(ends[:, 0] - starts[:, 0], ends[:, 1] - starts[:, 1])
        cost = self.w2 * lengths
        if self.uses_density:
            cost = cost + self.w1 * np.asarray(self.density.edge_costs(starts, ends), float)
        return cost

    def path_cost(self, points: np.ndarray) -> float:
        points = np.asarray(points, float)
        return float(self.edge_costs(points[:-1], points[1:]).sum()) if len(points) > 1 else 0.0

    def lower_bound(self, distance: np.ndarray | float) -> np.ndarray | float:
        """An admissible lower bound of the cost to cover a straight-line distance."""
        return self.w2 * np.asarray(distance)
