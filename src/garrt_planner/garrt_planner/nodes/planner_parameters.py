"""The planner node's ROS parameters: what a user tunes, with descriptors, ranges and choices, and the
core settings they make.

Every default comes from the core's own parameter classes (PlannerParameters, SearchParameters,
ColregsParameters, SupervisorParameters, ReplanParameters), so the node and `garrt plan` agree.
A running node applies a change at once, except where a parameter is read-only (fixed at start-up).
"""

from __future__ import annotations

import math
from typing import Any

from rclpy.parameter import Parameter

from garrt_enc.area.navigable_area import DEFAULT_DRAUGHT_M
from garrt_enc.chart.under_keel import UNDER_KEEL_TERMS
from garrt_enc.ros.parameters import ParameterSpec
from garrt_planner.encounter.colregs import ColregsParameters
from garrt_planner.encounter.target_tracks import DEFAULT_TIMEOUT_S
from garrt_planner.planning.problem import PlannerParameters
from garrt_planner.planning.replan_policy import ReplanParameters
from garrt_planner.planning.supervisor import SupervisorParameters
from garrt_planner.search.samplers import SAMPLERS, sampler_choices
from garrt_planner.search.search_types import SearchParameters

PLANNER = PlannerParameters()
SEARCH = PLANNER.search
COLREGS = PLANNER.colregs
SUPERVISOR = SupervisorParameters()
REPLAN = SUPERVISOR.replan
DURABILITIES = ("transient_local", "volatile")


def _route_problem(latlon: list) -> str | None:
    if not latlon:
        return None  # no route: the route comes on the nominal_route topic
    if len(latlon) < 4 or len(latlon) % 2:
        return f"nominal_route_latlon needs [lat0, lon0, lat1, lon1, ...] of 2 points or more, got {len(latlon)} values"
    if not all(-90.0 <= lat <= 90.0 for lat in latlon[0::2]) or not all(
        -180.0 <= lon <= 180.0 for lon in latlon[1::2]
    ):
        return "nominal_route_latlon: latitudes must be in [-90, 90] and longitudes in [-180, 180] deg"
    return None


def _unset_when_infinite(value: float) -> float:
    """A core default of "no limit" (inf) as a ROS parameter (NaN: not set; ROS numbers are finite)."""
    return math.nan if math.isinf(value) else value


def _infinite_when_unset(value: float) -> float:
    return math.inf if math.isnan(value) else value


PARAMETERS = [
    # own ship particulars (a VesselState's own length/draught win when it carries them)
    ParameterSpec("own_length_m", 180.0, "own ship length overall, m", minimum=1.0, maximum=500.0),
    ParameterSpec(
        "own_draught_m",
        DEFAULT_DRAUGHT_M,
        "own ship draught, m (selects the density grid class)",
        *UNDER_KEEL_TERMS["draught_m"][1:],
    ),
    ParameterSpec(
        "own_turning_radius_m", 500.0, "own ship minimum turning radius, m", minimum=0.0, maximum=20000.0
    ),
    ParameterSpec(
        "own_beam_m",
        math.nan,
        "own ship beam, m (NaN: the VesselState's, else from the length)",
        minimum=1.0,
        maximum=100.0,
    ),
    ParameterSpec(
        "own_yaw_time_constant_s",
        math.nan,
        "own ship Nomoto T: a turn ordered now takes effect after speed x T, s "
        "(NaN: from its length and speed, encounter/kinematics.py)",
        minimum=0.0,
        maximum=600.0,
    ),
    # cost and search
    ParameterSpec("w1", PLANNER.w1, "weight of the density term: w1 * integral(1 - F) ds", minimum=0.0),
    ParameterSpec("w2", PLANNER.w2, "weight of the path length", minimum=0.0),
    ParameterSpec(
        "time_budget_s", SEARCH.time_budget_s, "RRT* time budget per plan, s", minimum=0.01, maximum=60.0
    ),
    ParameterSpec(
        "deadline_margin_s",
        SUPERVISOR.deadline_margin_s,
        "a plan not back within budget + this margin is a TIMEOUT, s",
        minimum=0.0,
        maximum=60.0,
    ),
    ParameterSpec(
        "max_iterations", SEARCH.max_iterations, "RRT* iteration cap per plan", minimum=1, maximum=10**8
    ),
    ParameterSpec(
        "domain_margin_m",
        PLANNER.domain_margin_m,
        "kept clear beyond each target's 8L x 3.2L comfort zone, for track-keeping error, m",
        minimum=0.0,
        maximum=5000.0,
    ),
    ParameterSpec(
        "preferred_cpa_m",
        PLANNER.preferred_cpa_m,
        "the passing distance from a target a master prefers, asked first and relaxed where the water "
        "does not allow it (0: none), m",
        minimum=0.0,
        maximum=20000.0,
    ),
    ParameterSpec(
        "min_alteration_deg",
        PLANNER.min_alteration_deg,
        "a first alteration from the own course is at least this where the water allows (rule 8(b); 0: none), deg",
        minimum=0.0,
        maximum=90.0,
    ),
    ParameterSpec("step_m", SEARCH.step_m, "RRT* extension step, m", minimum=1.0, maximum=100000.0),
    ParameterSpec(
        "seed",
        SEARCH.seed,
        "random seed of the search (same inputs and seed: same plan)",
        minimum=0,
        maximum=2**32 - 1,
    ),
    ParameterSpec(
        "sampler",
        PLANNER.sampler,
        sampler_choices(),
        choices=tuple(SAMPLERS),
    ),
    ParameterSpec("guide", PLANNER.guide, "sail the navigation mesh's cheapest path into the tree first"),
    ParameterSpec(
        "density_share",
        PLANNER.density_share,
        "share of the samples drawn in proportion to F (with w1 > 0 and a density), the rest uniform",
        minimum=0.0,
        maximum=1.0,
    ),
    ParameterSpec(
        "cross_track_allowance_m",
        math.nan,
        "how far the track controller may stray from the track, kept clear besides half the beam, m "
        "(NaN: from the own ship's speed, yaw time constant and turning radius)",
        minimum=0.0,
        maximum=5000.0,
    ),
    # COLREGs and risk (defaults: see garrt_planner.encounter.colregs)
    ParameterSpec("dcpa_max_m", COLREGS.dcpa_max_m, "a target is at risk when DCPA <= this, m", minimum=0.0),
    ParameterSpec("tcpa_max_s", COLREGS.tcpa_max_s, "... and 0 <= TCPA <= this, s", minimum=0.0),
    ParameterSpec(
        "crossing_ahead_limit_m",
        _unset_when_infinite(COLREGS.crossing_ahead_limit_m),
        "crossing give-way: never across the target's track less than this ahead of it, m "
        "(NaN: nowhere ahead of it, as rule 15 says)",
        minimum=0.0,
    ),
    ParameterSpec(
        "head_on_bearing_deg",
        COLREGS.head_on_bearing_deg,
        "head-on: target within this of own bow, deg",
        minimum=0.0,
        maximum=90.0,
    ),
    ParameterSpec(
        "reciprocal_tolerance_deg",
        COLREGS.reciprocal_tolerance_deg,
        "head-on: courses reciprocal within this, deg",
        minimum=0.0,
        maximum=90.0,
    ),
    ParameterSpec(
        "overtaking_sector_deg",
        COLREGS.overtaking_sector_deg,
        "overtaking: relative bearing beyond this (rule 13: 112.5), deg",
        minimum=90.0,
        maximum=180.0,
    ),
    # replanning
    ParameterSpec(
        "assess_period_s",
        SUPERVISOR.assess_period_s,
        "how often the traffic is assessed, s",
        minimum=0.05,
        maximum=60.0,
    ),
    ParameterSpec(
        "replan_period_s", REPLAN.period_s, "replan at least this often in an encounter, s", minimum=0.5
    ),
    ParameterSpec(
        "target_position_tolerance_m",
        REPLAN.target_position_tolerance_m,
        "replan when a target is this far from its predicted position, m",
        minimum=0.0,
    ),
    ParameterSpec(
        "target_course_tolerance_deg",
        REPLAN.target_course_tolerance_deg,
        "... or its course changed by more than this, deg",
        minimum=0.0,
        maximum=180.0,
    ),
    ParameterSpec(
        "goal_past_encounter_m",
        SUPERVISOR.goal_past_encounter_m,
        "goal distance along the route past the own ship's position at TCPA, m",
        minimum=0.0,
    ),
    ParameterSpec(
        "track_timeout_s", DEFAULT_TIMEOUT_S, "AIS/target tracks older than this are dropped, s", minimum=1.0
    ),
    # inputs and outputs
    ParameterSpec(
        "nominal_route_latlon",
        [],
        "nominal route [lat0, lon0, lat1, lon1, ...], deg",
        array_type=Parameter.Type.DOUBLE_ARRAY,
        check=_route_problem,
    ),
    ParameterSpec(
        "nominal_route_durability",
        DURABILITIES[0],
        "durability of the nominal_route subscription: transient_local (latched publishers only) or "
        "volatile (any publisher; a latched route is then missed if published before the planner starts)",
        choices=DURABILITIES,
        read_only=True,
    ),
    ParameterSpec(
        "frame_id",
        "map",
        "frame of the plans, markers and Path published (x = east, y = north)",
        check=lambda name: None if name.strip() else "frame_id must name a frame, got an empty name",
        read_only=True,
    ),
    ParameterSpec(
        "use_density_service", True, "ask density_node's get_density_grid when no grid was received"
    ),
    ParameterSpec("publish_tree", False, "add the search tree to the RViz markers"),
]

SPECS = {spec.name: spec for spec in PARAMETERS}


def planner_parameters(values: dict[str, Any]) -> PlannerParameters:
    """The planner core's settings from the parameter values."""
    search = SearchParameters(
        step_m=values["step_m"],
        time_budget_s=values["time_budget_s"],
        max_iterations=values["max_iterations"],
        seed=values["seed"],
    )
    colregs = ColregsParameters(
        overtaking_sector_deg=values["overtaking_sector_deg"],
        head_on_bearing_deg=values["head_on_bearing_deg"],
        reciprocal_tolerance_deg=values["reciprocal_tolerance_deg"],
        dcpa_max_m=values["dcpa_max_m"],
        tcpa_max_s=values["tcpa_max_s"],
        crossing_ahead_limit_m=_infinite_when_unset(values["crossing_ahead_limit_m"]),
    )
    allowance = values["cross_track_allowance_m"]
    return PlannerParameters(
        w1=values["w1"],
        w2=values["w2"],
        search=search,
        colregs=colregs,
        sampler=values["sampler"],
        guide=values["guide"],
        density_share=values["density_share"],
        domain_margin_m=values["domain_margin_m"],
        preferred_cpa_m=values["preferred_cpa_m"],
        min_alteration_deg=values["min_alteration_deg"],
        cross_track_allowance_m=None if math.isnan(allowance) else allowance,
    )


def supervisor_parameters(values: dict[str, Any]) -> SupervisorParameters:
    """When and towards what the node plans, from the parameter values."""
    replan = ReplanParameters(
        period_s=values["replan_period_s"],
        target_position_tolerance_m=values["target_position_tolerance_m"],
        target_course_tolerance_deg=values["target_course_tolerance_deg"],
    )
    return SupervisorParameters(
        assess_period_s=values["assess_period_s"],
        goal_past_encounter_m=values["goal_past_encounter_m"],
        deadline_margin_s=values["deadline_margin_s"],
        replan=replan,
    )
