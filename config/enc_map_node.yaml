# enc_map_node for the node suite (launch/garrt.launch.py, launch/sim.launch.py): the embedded
# synthetic strait of config/demo.yaml. For real cells set `synthetic: false` and
# `chart_paths: [/path/to/US4MD81M.000]`. Parameters: garrt_enc/enc_map_node.py PARAMETERS.
enc_map_node:
  ros__parameters:
    synthetic: true
    draught_m: 8.0
    clearance_m: 0.5
    simplify_m: 10.0
    hazard_buffer_m: 20.0
    origin_lat: 55.5       # the map frame of every node of the suite
    origin_lon: 10.5
