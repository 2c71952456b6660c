# own_ship_node for launch/sim.launch.py: the own ship of config/demo.yaml, and the simulation's
# clock source (/clock at clock_rate x real time; every other node runs with use_sim_time).
# Parameters: garrt_ais_sim/own_ship_node.py PARAMETERS.
own_ship_node:
  ros__parameters:
    lat: 55.49998
    lon: 10.43670
    course_deg: 95.0
    speed_kn: 12.0
    length_m: 150.0
    draught_m: 8.0
    turning_radius_m: 400.0
    nomoto_time_constant_s: 20.0
    lookahead_m: 450.0
    nominal_route_latlon: [55.49998, 10.43670, 55.49841, 10.44937, 55.49743, 10.46203, 55.49743, 10.47468,
                           55.49842, 10.48734, 55.50000, 10.50000, 55.50158, 10.51266, 55.50256, 10.52532]
    origin_lat: 55.5
    origin_lon: 10.5
    publish_clock: true
    clock_rate: 1.0
