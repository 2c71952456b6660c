"""Nearest and near queries of the tree: a uniform grid hash of node indices.

Cells are one step wide, so a Near ball (radius <= step) around a point spans its 3 x 3 block of cells.
"""

from __future__ import annotations

import math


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
