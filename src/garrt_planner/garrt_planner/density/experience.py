"""Whose experience the own ship learns from: the draught class of the density grid it plans with.

The paper's N_D holds the vessels at least as deep as the own ship. A grid of draught class D holds
the vessels drawing at least D, so of the grids at hand the right one is the shallowest class at or
above the own draught: every vessel in it draws at least as much as the own ship, and of such grids
it holds the most positions. A shallower class would teach the own ship the tracks of vessels that
can use water it cannot. Where no class is deep enough, the deepest there is stands in, and
`deep_enough` says so (the chart still keeps the own ship in water deep enough for it: only the
preference for well-sailed water is weaker).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass


@dataclass(frozen=True)
class ExperienceClass:
    min_draught_m: float  # the grid's class: its vessels draw at least this
    own_draught_m: float

    @property
    def deep_enough(self) -> bool:
        return self.min_draught_m >= self.own_draught_m

    def describe(self) -> str:
        if self.deep_enough:
            return (
                f"density of vessels >= {self.min_draught_m:g} m deep (own draught {self.own_draught_m:g} m)"
            )
        return (
            f"no density grid of vessels >= {self.own_draught_m:g} m deep (the own draught): using the "
            f"deepest class, vessels >= {self.min_draught_m:g} m, which includes shallower vessels"
        )


def experience_class(classes: Iterable[float], own_draught_m: float) -> ExperienceClass | None:
    """The draught class to plan with among `classes` (the grids' min_draught_m), None when empty."""
    available = sorted(set(classes))
    if not available:
        return None
    deep_enough = [d for d in available if d >= own_draught_m]
    return ExperienceClass(deep_enough[0] if deep_enough else available[-1], own_draught_m)
