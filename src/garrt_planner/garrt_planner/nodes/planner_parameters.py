"""The planner node's ROS parameters: what a user tunes, with descriptors and defaults.

Defaults come from the core's own parameter classes, so the node and `garrt plan` agree.
"""

from __future__ import annotations

from rclpy.parameter import Parameter

from garrt_enc.ros_parameters import ParameterSpec
from garrt_planner.encounter.colregs import ColregsParameters
from garrt_planner.encounter.target_tracks import DEFAULT_TIMEOUT_S
from garrt_planner.planning.planner import DEFAULT_DOMAIN_MARGIN_M
from garrt_planner.planning.replan_policy import ReplanParameters
from garrt_planner.search.rrt_star import SearchParameters

SEARCH_DEFAULTS = SearchParameters()

PARAMETERS = [
    # own ship particulars (a VesselState's own length/draught win when it carries them)
    ParameterSpec("own_length_m", 180.0, "own ship length overall, m", minimum=1.0, maximum=500.0),
    ParameterSpec(
        "own_draught_m",
        9.5,
        "own ship draught, m (selects the density grid class)",
        minimum=0.0,
        maximum=30.0,
    ),
    ParameterSpec(
        "own_turning_radius_m", 500.0, "own ship minimum turning radius, m", minimum=0.0, maximum=20000.0
    ),
    # cost and search
    ParameterSpec("w1", 1.0, "weight of the density term: w1 * integral(1 - F) ds", minimum=0.0),
    ParameterSpec("w2", 1.0, "weight of the path length", minimum=0.0),
    ParameterSpec(
        "time_budget_s",
        SEARCH_DEFAULTS.time_budget_s,
        "RRT* time budget per plan, s",
        minimum=0.01,
        maximum=60.0,
    ),
    ParameterSpec(
        "deadline_margin_s",
        0.5,
        "a plan not back within budget + this margin is a TIMEOUT, s",
        minimum=0.0,
        maximum=60.0,
    ),
    ParameterSpec("max_iterations", SEARCH_DEFAULTS.max_iterations, "RRT* iteration cap per plan"),
    ParameterSpec(
        "domain_margin_m",
        DEFAULT_DOMAIN_MARGIN_M,
        "kept clear beyond each target's 8L x 3.2L comfort zone, for track-keeping error, m",
        minimum=0.0,
        maximum=5000.0,
    ),
    ParameterSpec("step_m", SEARCH_DEFAULTS.step_m, "RRT* extension step, m", minimum=1.0, maximum=100000.0),
    ParameterSpec(
        "seed", SEARCH_DEFAULTS.seed, "random seed of the search (same inputs and seed: same plan)"
    ),
    ParameterSpec("sampler", "triangulation", "triangulation (the paper's) or rejection (the baseline)"),
    # COLREGs and risk (defaults: see garrt_planner.encounter.colregs)
    ParameterSpec(
        "dcpa_max_m", ColregsParameters.dcpa_max_m, "a target is at risk when DCPA <= this, m", minimum=0.0
    ),
    ParameterSpec("tcpa_max_s", ColregsParameters.tcpa_max_s, "... and 0 <= TCPA <= this, s", minimum=0.0),
    ParameterSpec(
        "head_on_bearing_deg",
        ColregsParameters.head_on_bearing_deg,
        "head-on: target within this of own bow, deg",
        minimum=0.0,
        maximum=90.0,
    ),
    ParameterSpec(
        "reciprocal_tolerance_deg",
        ColregsParameters.reciprocal_tolerance_deg,
        "head-on: courses reciprocal within this, deg",
        minimum=0.0,
        maximum=90.0,
    ),
    ParameterSpec(
        "overtaking_sector_deg",
        ColregsParameters.overtaking_sector_deg,
        "overtaking: relative bearing beyond this (rule 13: 112.5), deg",
        minimum=90.0,
        maximum=180.0,
    ),
    # replanning
    ParameterSpec("assess_period_s", 1.0, "how often the traffic is assessed, s", minimum=0.05, maximum=60.0),
    ParameterSpec(
        "replan_period_s",
        ReplanParameters.period_s,
        "replan at least this often in an encounter, s",
        minimum=0.5,
    ),
    ParameterSpec(
        "target_position_tolerance_m",
        ReplanParameters.target_position_tolerance_m,
        "replan when a target is this far from its predicted position, m",
        minimum=0.0,
    ),
    ParameterSpec(
        "target_course_tolerance_deg",
        ReplanParameters.target_course_tolerance_deg,
        "... or its course changed by more than this, deg",
        minimum=0.0,
    ),
    ParameterSpec(
        "goal_past_encounter_m",
        1500.0,
        "goal distance along the route past the own ship's position at TCPA, m",
        minimum=0.0,
    ),
    ParameterSpec(
        "track_timeout_s", DEFAULT_TIMEOUT_S, "AIS/target tracks older than this are dropped, s", minimum=1.0
    ),
    ParameterSpec(
        "nominal_route_latlon",
        [],
        "nominal route [lat0, lon0, lat1, lon1, ...], deg",
        array_type=Parameter.Type.DOUBLE_ARRAY,
    ),
    ParameterSpec(
        "use_density_service", True, "ask density_node's get_density_grid when no grid was received"
    ),
    ParameterSpec("publish_tree", False, "add the search tree to the RViz markers"),
]
