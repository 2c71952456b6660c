# planner_node for the node suite: the own ship and route of config/demo.yaml.
# Parameters: garrt_planner/nodes/planner_parameters.py PARAMETERS.
planner_node:
  ros__parameters:
    own_length_m: 150.0
    own_draught_m: 8.0
    own_turning_radius_m: 400.0
    w1: 1.0
    w2: 1.0
    time_budget_s: 1.0
    max_iterations: 20000
    step_m: 200.0
    seed: 1
    # the deep channel's centre line, [lat0, lon0, lat1, lon1, ...] deg
    nominal_route_latlon: [55.49998, 10.43670, 55.49841, 10.44937, 55.49743, 10.46203, 55.49743, 10.47468,
                           55.49842, 10.48734, 55.50000, 10.50000, 55.50158, 10.51266, 55.50256, 10.52532]
