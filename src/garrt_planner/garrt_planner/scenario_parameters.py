"""A scenario YAML as parameters of the node suite (enc_map_node, planner_node), so the simulated
bridge and the offline planner run the same encounter with the same settings."""

from __future__ import annotations

from typing import Any

from garrt_planner.scenario import Scenario, chart_paths


def enc_map_parameters(scenario: Scenario) -> dict[str, Any]:
    chart = scenario.chart
    params: dict[str, Any] = {
        "chart_paths": [str(p) for p in chart_paths(scenario)],
        "draught_m": float(scenario.own_ship.draught_m),
        "clearance_m": float(chart["clearance_m"]),
        "simplify_m": float(chart["simplify_m"]),
    }
    if chart.get("geofilter"):
        params["geofilter"] = [float(v) for v in chart["geofilter"]]
    return params


def planner_parameters(scenario: Scenario) -> dict[str, Any]:
    own, planner = scenario.own_ship, scenario.planner
    route = scenario.nominal_route or [(own.lat, own.lon), scenario.goal]
    return {
        "own_length_m": float(own.length_m),
        "own_draught_m": float(own.draught_m),
        "own_turning_radius_m": float(own.turning_radius_m),
        "w1": float(planner["w1"]),
        "w2": float(planner["w2"]),
        "time_budget_s": float(planner["time_budget_s"]),
        "max_iterations": int(planner["max_iterations"]),
        "step_m": float(planner["step_m"]),
        "seed": int(planner["seed"]),
        "nominal_route_latlon": [float(v) for point in route for v in point],
    }
