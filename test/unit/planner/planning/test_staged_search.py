"""The search in stages: which validator holds from which share of the budget on."""

from __future__ import annotations

import dataclasses

import shapely
from planner_fixtures import own_ship, params, target

from garrt_enc.area.navigable_area import NavigableArea
from garrt_enc.local_frame import LocalFrame
from garrt_planner.planning.problem import PlanningProblem
from garrt_planner.planning.setup import reaction_straight
from garrt_planner.planning.staged_search import RELAXED_SHARE, SIDE_FREE_SHARE, StagedSearch
from garrt_planner.search.motion_validator import MotionValidator
from garrt_planner.search.objective import grounding_aware_objective

OPEN = NavigableArea.from_geometry(shapely.box(-9000.0, -9000.0, 9000.0, 9000.0), LocalFrame(55.5, 10.5), 9.0)
OWN = own_ship(0.0, 0.0, 0.0, 12.0)


def _shares(preferred_cpa_m: float, preferred_passing) -> list[float]:
    ahead = target(0.0, 5000.0, 0.0, 5.0, mmsi=1)
    p = dataclasses.replace(params(), preferred_cpa_m=preferred_cpa_m)
    search = StagedSearch(PlanningProblem(OPEN, OWN, (0.0, 8000.0), [ahead]), p, MotionValidator(OPEN, OWN, [ahead]),
                          grounding_aware_objective(0.0, 1.0, None), reaction_straight(OWN), preferred_passing,
                          None, 0.0, None)  # fmt: skip
    return [share for share, _ in search._relaxation_levels(reaction_straight(OWN))]


def test_the_comfort_zones_alone_hold_from_the_relaxed_share_where_no_side_is_preferred():
    assert _shares(926.0, None) == [0.0, RELAXED_SHARE]
    assert _shares(0.0, None) == [0.0]


def test_a_preferred_side_is_dropped_only_from_its_own_share():
    assert _shares(926.0, []) == [0.0, RELAXED_SHARE, SIDE_FREE_SHARE]
    assert _shares(0.0, []) == [0.0, SIDE_FREE_SHARE]
