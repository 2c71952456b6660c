"""Where the search draws its samples: a uniform sampler of the water, narrowed to the informed set.

Before the first solution every sample comes from the base sampler (garrt_enc.sampling: the paper's
triangulation sampler or the rejection baseline). Once a path of cost c_best exists, only points in
the ellipse with foci start and goal and the objective's transverse diameter can lie on a better path
(Gammell et al. 2014): samples are then drawn from the ellipse and kept in water, or drawn from the
base sampler and kept in the ellipse, whichever costs less per accepted sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from garrt_enc.navigable_area import NavigableArea
from garrt_enc.sampling import POINT_IN_WATER_TEST_S, Sampler

MAX_DRAWS = 64  # batches drawn before settling for fewer samples (the ellipse holds the current path)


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


class InformedSampler:
    """Uniform samples of the water, inside the informed ellipse once there is one."""

    def __init__(self, base: Sampler, area: NavigableArea) -> None:
        self.base, self.area = base, area

    def sample(self, n: int, rng: np.random.Generator, region: Ellipse | None = None) -> np.ndarray:
        if region is None:
            return self.base.sample(n, rng)
        from_ellipse = (
            POINT_IN_WATER_TEST_S * region.area_m2 < self.base.seconds_per_sample * self.area.area_m2
        )
        out, have = [], 0
        for _ in range(MAX_DRAWS):
            if from_ellipse:
                pts = region.sample(4 * n, rng)
                pts = pts[self.area.contains(pts[:, 0], pts[:, 1])]
            else:
                pts = self.base.sample(4 * n, rng)
                pts = pts[region.contains(pts)]
            out.append(pts)
            have += len(pts)
            if have >= n:
                break
        pts = np.vstack(out)
        return pts[:n] if len(pts) else self.base.sample(n, rng)
