"""Nearest and Near queries of the tree, behind the small interface the search asks (Neighbours), so
that another structure can serve them.

GridNeighbours: a uniform grid hash of node indices. Cells are one step wide, so a Near ball (radius
<= step) around a point spans its 3 x 3 block of cells.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol

import numpy as np

BRUTE_FORCE_NODES = 256  # below this many nodes a numpy scan beats the grid's rings
NEAREST_RINGS = 1  # grid rings searched before falling back to a full scan


class Neighbours(Protocol):
    """The nodes a search may connect to, by index into the positions the tree keeps."""

    def add(self, index: int, point: np.ndarray) -> None: ...

    def remove(self, index: int, point: np.ndarray) -> None: ...

    def nearest(self, p: np.ndarray, exclude: int = -1) -> int:
        """The node nearest to p, never `exclude` (-1: none)."""
        ...

    def near(self, p: np.ndarray, radius: float) -> np.ndarray:
        """The added nodes within radius of p (radius at most the step)."""
        ...


class NodeGrid:
    def __init__(self, cell: float) -> None:
        self.cell = cell
        self.cells: dict[tuple[int, int], list[int]] = {}

    def key(self, x: float, y: float) -> tuple[int, int]:
        return math.floor(x / self.cell), math.floor(y / self.cell)

    def insert(self, index: int, x: float, y: float) -> None:
        self.cells.setdefault(self.key(x, y), []).append(index)

    def remove(self, index: int, x: float, y: float) -> None:
        self.cells[self.key(x, y)].remove(index)

    def ring(self, ix: int, iy: int, k: int) -> list[int]:
        """The nodes in the ring of cells k cells away from cell (ix, iy) (k = 0: the cell itself)."""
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


class GridNeighbours:
    """Neighbours from a NodeGrid of one step's cells; `positions()` gives the positions of all the
    tree's nodes (those not added too), scanned whole while the tree is small."""

    def __init__(self, step_m: float, positions: Callable[[], np.ndarray]) -> None:
        self.grid = NodeGrid(step_m)
        self.positions = positions
        self._block: tuple = (None, -1, None, None)  # (point, nodes, indices, squared distances)

    def add(self, index: int, point: np.ndarray) -> None:
        self.grid.insert(index, point[0], point[1])

    def remove(self, index: int, point: np.ndarray) -> None:
        self.grid.remove(index, point[0], point[1])

    def nearest(self, p: np.ndarray, exclude: int = -1) -> int:
        pos = self.positions()
        if len(pos) > BRUTE_FORCE_NODES:
            ix, iy = self.grid.key(p[0], p[1])
            candidates: list[int] = self.grid.ring(ix, iy, 0)
            for k in range(1, NEAREST_RINGS + 1):
                candidates += self.grid.ring(ix, iy, k)
                if candidates:
                    idx = np.array(candidates)
                    d = pos[idx] - p
                    d *= d
                    d2 = d[:, 0] + d[:, 1]
                    if k == 1:  # the 3 x 3 block of p: Near reuses it when p is not moved
                        self._block = (p, len(pos), idx, d2)
                    j = int(d2.argmin())
                    if d2[j] <= (k * self.grid.cell) ** 2:
                        return int(idx[j])
        d = pos - p
        d *= d
        d2 = d[:, 0] + d[:, 1]
        if exclude >= 0:
            d2[exclude] = math.inf
        return int(d2.argmin())

    def near(self, p: np.ndarray, radius: float) -> np.ndarray:
        pos = self.positions()
        point, n, idx, d2 = self._block
        if not (p is point and n == len(pos)):
            idx = np.array(self.grid.block(p[0], p[1]), dtype=np.int64)
            if not len(idx):
                return idx
            d = pos[idx] - p
            d *= d
            d2 = d[:, 0] + d[:, 1]
        return idx[d2 <= radius * radius]
