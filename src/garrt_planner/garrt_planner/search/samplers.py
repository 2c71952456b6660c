"""Where the search draws its samples: a mixture of uniform samples of the water and samples where the
experience is, narrowed to the informed set.

The uniform part comes from the base sampler (garrt_enc.mesh.sampling: the paper's triangulation sampler or
the rejection baseline). With a density, a share of the samples is drawn in proportion to F
(DensitySampler: an alias table over the grid cells in the water, jittered within the cell), where a
grounding-aware path wants its nodes. Once a path of cost c_best exists, only points in the ellipse
with foci start and goal and the objective's transverse diameter can lie on a better path (Gammell et
al. 2014): uniform samples are then drawn from the ellipse and kept in water, or drawn from the base
sampler and kept in the ellipse, whichever costs less per accepted sample; density samples are kept
in the ellipse.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from garrt_enc.area.navigable_area import NavigableArea
from garrt_enc.mesh.sampling import POINT_IN_WATER_TEST_S, Sampler, alias_table
from garrt_planner.search.objective import DensityField

MAX_DRAWS = 64  # batches drawn before settling for fewer samples (the ellipse holds the current path)
S = TypeVar("S", bound=Callable[[NavigableArea], Sampler])

# The uniform samplers of the water by the names the planner's `sampler` parameter takes, each a maker
# of a Sampler from the navigable area. A new one is a class taking the area, in this module, under
# @uniform_sampler("its name", "a few words on it").
SAMPLERS: dict[str, Callable[[NavigableArea], Sampler]] = {}
_NOTES: dict[str, str] = {}


def uniform_sampler(name: str, note: str) -> Callable[[S], S]:
    """Registers a maker of a uniform sampler of the water under the name the parameter gives."""

    def register(make: S) -> S:
        SAMPLERS[name], _NOTES[name] = make, note
        return make

    return register


def sampler_choices() -> str:
    """The registered samplers in words: "a (its note), b (...) or c (...)"."""
    named = [f"{name} ({note})" for name, note in _NOTES.items()]
    return " or ".join([", ".join(named[:-1]), named[-1]]) if len(named) > 1 else named[0]


uniform_sampler("triangulation", "the paper's")(NavigableArea.triangulation_sampler)
uniform_sampler("rejection", "the baseline")(NavigableArea.rejection_sampler)


@dataclass(frozen=True)
class Ellipse:
    centre: np.ndarray  # (2,)
    semi_major: float
    semi_minor: float
    angle: float  # of the major axis, counterclockwise from east

    @classmethod
    def informed(cls, start: np.ndarray, goal: np.ndarray, diameter: float) -> Ellipse:
        a = 0.5 * diameter
        half_focal = 0.5 * float(np.hypot(*(goal - start)))
        d = goal - start
        return cls(0.5 * (start + goal), a, math.sqrt(max(a * a - half_focal * half_focal, 0.0)),
                   math.atan2(d[1], d[0]))  # fmt: skip

    @property
    def area_m2(self) -> float:
        return math.pi * self.semi_major * self.semi_minor

    def _rotation(self) -> np.ndarray:
        c, s = math.cos(self.angle), math.sin(self.angle)
        return np.array([[c, -s], [s, c]])

    def contains(self, points: np.ndarray) -> np.ndarray:
        local = (points - self.centre) @ self._rotation()
        return (local[:, 0] / self.semi_major) ** 2 + (local[:, 1] / max(self.semi_minor, 1e-9)) ** 2 <= 1.0

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        r, phi = np.sqrt(rng.random(n)), 2.0 * math.pi * rng.random(n)
        local = np.column_stack([self.semi_major * r * np.cos(phi), self.semi_minor * r * np.sin(phi)])
        return self.centre + local @ self._rotation().T


MIN_CELL_DENSITY = 1e-3  # cells of lower F hold a negligible share of the samples: left out
DENSITY_DRAWS = 4  # batches of density samples drawn for the informed set; the uniform part fills the rest


class DensitySampler:
    """Points in proportion to F over the water: a grid cell with probability proportional to its F
    (Walker's alias table over the cells whose centre lies in the water), then a uniform point in the
    cell; points that fall outside the water are drawn again."""

    def __init__(self, density: DensityField, water: BaseGeometry) -> None:
        values, resolution = np.asarray(density.values, float), density.resolution_m
        rows, cols = np.nonzero(values >= MIN_CELL_DENSITY)
        north, east = density.north0 + rows * resolution, density.east0 + cols * resolution
        shapely.prepare(water)
        inside = shapely.contains_xy(water, east, north)
        if not inside.any():
            raise ValueError("the density has no cell with F > 0 in the water")  # see DensitySampler.over
        self.centres = np.column_stack([east[inside], north[inside]])
        self.weights = values[rows[inside], cols[inside]]
        self.resolution, self.water = resolution, water
        self._prob, self._alias = alias_table(self.weights)

    @classmethod
    def over(cls, density: DensityField, water: BaseGeometry) -> DensitySampler | None:
        """The sampler, or None when no cell of the water has any F to sample."""
        try:
            return cls(density, water)
        except ValueError:
            return None

    @property
    def seconds_per_sample(self) -> float:
        return POINT_IN_WATER_TEST_S

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        out, have = np.empty((n, 2)), 0
        for _ in range(MAX_DRAWS):
            r = rng.random((3, n))
            scaled = r[0] * len(self._prob)
            column = scaled.astype(np.intp)
            cell = np.where(scaled - column < self._prob[column], column, self._alias[column])
            pts = self.centres[cell] + (r[1:].T - 0.5) * self.resolution
            pts = pts[shapely.contains_xy(self.water, pts[:, 0], pts[:, 1])]
            take = min(len(pts), n - have)
            out[have : have + take] = pts[:take]
            have += take
            if have == n:
                break
        return out[:have]


class InformedSampler:
    """Uniform samples of the water mixed with a share of density samples, inside the informed ellipse
    once there is one."""

    def __init__(
        self,
        base: Sampler,
        area: NavigableArea,
        density: DensitySampler | None = None,
        density_share: float = 0.0,
    ) -> None:
        if not 0.0 <= density_share <= 1.0:
            raise ValueError(f"density_share must be in [0, 1], got {density_share}")
        self.base, self.area = base, area
        self.density, self.density_share = density, (density_share if density is not None else 0.0)

    def sample(self, n: int, rng: np.random.Generator, region: Ellipse | None = None) -> np.ndarray:
        if not self.density_share:
            return self._uniform(n, rng, region)
        dense = self._dense(int(rng.binomial(n, self.density_share)), rng, region)
        mixed = np.vstack([dense, self._uniform(n - len(dense), rng, region)])
        return mixed[rng.permutation(len(mixed))]

    def _dense(self, n: int, rng: np.random.Generator, region: Ellipse | None) -> np.ndarray:
        """Up to n density samples (fewer when the informed set holds little of F)."""
        if region is None or not n:
            return self.density.sample(n, rng)
        return _kept_draws(lambda m: self.density.sample(m, rng), region.contains, n, DENSITY_DRAWS)

    def _uniform(self, n: int, rng: np.random.Generator, region: Ellipse | None) -> np.ndarray:
        if region is None or not n:
            return self.base.sample(n, rng)
        if POINT_IN_WATER_TEST_S * region.area_m2 < self.base.seconds_per_sample * self.area.area_m2:
            pts = _kept_draws(lambda m: region.sample(m, rng), lambda p: self.area.contains(p[:, 0], p[:, 1]), n,
                              MAX_DRAWS)  # fmt: skip
        else:
            pts = _kept_draws(lambda m: self.base.sample(m, rng), region.contains, n, MAX_DRAWS)
        return pts if len(pts) else self.base.sample(n, rng)


def _kept_draws(draw: Callable[[int], np.ndarray], keep: Callable[[np.ndarray], np.ndarray], n: int,
                batches: int) -> np.ndarray:  # fmt: skip
    """Up to n points: batches of 4 n drawn by `draw`, those `keep` accepts, at most `batches` of them."""
    out, have = [np.zeros((0, 2))], 0
    for _ in range(batches):
        pts = draw(4 * n)
        pts = pts[keep(pts)]
        out.append(pts)
        have += len(pts)
        if have >= n:
            break
    return np.vstack(out)[:n]
