"""The converged reference of the live-budget benchmark: a dense lattice shortest path, independent of the planner.

Nodes on a square lattice of spacing h (25 m) inside the water eroded by the planner's margin (so the
reference keeps from unsafe water what the planner's track keeps); 16-connected edges (offsets (1, 0),
(1, 1), (2, 1) and their turns), each kept when the whole segment lies in that water (shapely.covers);
an edge costs the integral of w1 (1 - F) + w2 along it, F bilinear between the grid's cell centres and
0 outside them (scipy.ndimage.map_coordinates), by the trapezoid rule at most h / 8 apart. The start
and the goal join the lattice nodes within 2 h that they see. scipy's Dijkstra gives the cheapest
lattice path, which is then shortened greedily: from each kept point, the farthest later point whose
straight segment lies in the water and costs no more than the path it replaces.

Nothing here imports the planner: the cost integral, the graph and the shortening are written anew,
so that the benchmark does not measure the planner against itself.
"""

from __future__ import annotations

import numpy as np
import shapely
from scipy.ndimage import map_coordinates
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

SPACING_M = 25.0
OFFSETS = ((1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 2), (2, -1), (1, -2))  # each edge once: 16-connected
SAMPLES_PER_SPACING = 8
SHORTCUT_WINDOW = 400  # lattice points a shortcut may jump


class Field:
    """F of a density grid (values, north0, east0, resolution_m), bilinear, 0 outside the cell centres."""

    def __init__(self, grid) -> None:
        self.values = np.asarray(grid.values, float)
        self.north0, self.east0, self.resolution = grid.north0, grid.east0, grid.resolution_m

    def at(self, east: np.ndarray, north: np.ndarray) -> np.ndarray:
        rows = (np.asarray(north) - self.north0) / self.resolution
        cols = (np.asarray(east) - self.east0) / self.resolution
        return map_coordinates(self.values, [rows.ravel(), cols.ravel()], order=1, mode="constant", cval=0.0)


def segment_costs(a: np.ndarray, b: np.ndarray, field: Field | None, w1: float, w2: float) -> np.ndarray:
    """Integral of w1 (1 - F) + w2 along each segment a[i] -> b[i] (trapezoid rule)."""
    length = np.hypot(*(b - a).T)
    if field is None or w1 == 0.0:  # the planner has no density term then: cost = w2 * length
        return w2 * length
    out = np.empty(len(a))
    steps = np.maximum(1, np.ceil(length / (SPACING_M / SAMPLES_PER_SPACING))).astype(int)
    for count in np.unique(steps):  # segments of one sample count together
        rows = np.flatnonzero(steps == count)
        t = np.linspace(0.0, 1.0, count + 1)
        points = a[rows, None, :] + t[None, :, None] * (b[rows] - a[rows])[:, None, :]
        discomfort = 1.0 - field.at(points[..., 0], points[..., 1]).reshape(len(rows), count + 1)
        mean = (discomfort[:, 1:] + discomfort[:, :-1]).sum(axis=1) / (2.0 * count)
        out[rows] = length[rows] * (w1 * mean + w2)
    return out


def _lattice(water, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """(k, 2) lattice nodes in the water and a (rows, cols) array of node numbers (-1: not in the water)."""
    x0, y0, x1, y1 = water.bounds
    cc, rr = np.meshgrid(np.arange(int((x1 - x0) / spacing) + 1), np.arange(int((y1 - y0) / spacing) + 1))
    east, north = x0 + cc * spacing, y0 + rr * spacing
    inside = shapely.contains_xy(water, east, north)
    number = np.full(east.shape, -1, dtype=np.int64)
    number[inside] = np.arange(int(inside.sum()))
    return np.column_stack([east[inside], north[inside]]), number


def _edges(water, nodes: np.ndarray, number: np.ndarray) -> np.ndarray:
    """(e, 2) node pairs of the 16-connected lattice whose segment lies in the water."""
    rows, cols = number.shape
    pairs = []
    for dc, dr in OFFSETS:
        here = number[max(0, -dr) : rows - max(0, dr), max(0, -dc) : cols - max(0, dc)]
        there = number[max(0, dr) : rows + min(0, dr), max(0, dc) : cols + min(0, dc)]
        both = (here >= 0) & (there >= 0)
        pairs.append(np.column_stack([here[both], there[both]]))
    pairs = np.vstack(pairs)
    lines = shapely.linestrings(np.stack([nodes[pairs[:, 0]], nodes[pairs[:, 1]]], axis=1))
    return pairs[shapely.covers(water, lines)]


def _joins(water, nodes: np.ndarray, point: np.ndarray, which: int, spacing: float) -> np.ndarray:
    near = np.flatnonzero(np.hypot(*(nodes - point).T) <= 2.0 * spacing)
    lines = shapely.linestrings(np.stack([np.repeat(point[None], len(near), axis=0), nodes[near]], axis=1))
    near = near[shapely.covers(water, lines)]
    return np.column_stack([np.full(len(near), which), near])


def shorten(points: np.ndarray, water, field: Field | None, w1: float, w2: float) -> np.ndarray:
    """Greedy shortcuts of a polyline that stay in the water and cost no more than what they replace."""
    legs = np.concatenate([[0.0], np.cumsum(segment_costs(points[:-1], points[1:], field, w1, w2))])
    kept, i = [0], 0
    while i < len(points) - 1:
        ahead = np.arange(i + 1, min(len(points), i + 1 + SHORTCUT_WINDOW))
        starts = np.repeat(points[i][None], len(ahead), axis=0)
        direct = segment_costs(starts, points[ahead], field, w1, w2)
        lines = shapely.linestrings(np.stack([starts, points[ahead]], axis=1))
        ok = (direct <= legs[ahead] - legs[i] + 1e-9) & shapely.covers(water, lines)
        i = int(ahead[np.flatnonzero(ok)[-1]]) if ok.any() else i + 1
        kept.append(i)
    return points[kept]


def reference_path(water, start: np.ndarray, goal: np.ndarray, field: Field | None, w1: float, w2: float,
                   spacing: float = SPACING_M) -> tuple[float, np.ndarray] | None:  # fmt: skip
    """(cost, (k, 2) path) of the shortened lattice path from start to goal in `water`; None if none."""
    shapely.prepare(water)
    nodes, number = _lattice(water, spacing)
    edges = _edges(water, nodes, number)
    n = len(nodes)
    everything = np.vstack([nodes, start, goal])
    edges = np.vstack(
        [edges, _joins(water, nodes, start, n, spacing), _joins(water, nodes, goal, n + 1, spacing)]
    )
    weight = segment_costs(everything[edges[:, 0]], everything[edges[:, 1]], field, w1, w2) + 1e-12
    graph = coo_matrix((weight, (edges[:, 0], edges[:, 1])), shape=(n + 2, n + 2)).tocsr()
    cost, predecessor = dijkstra(graph, directed=False, indices=n, return_predecessors=True)
    if not np.isfinite(cost[n + 1]):
        return None
    chain = [n + 1]
    while chain[-1] != n:
        chain.append(int(predecessor[chain[-1]]))
    path = shorten(everything[chain[::-1]], water, field, w1, w2)
    return float(segment_costs(path[:-1], path[1:], field, w1, w2).sum()), path
