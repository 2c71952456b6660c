# traffic_node for launch/sim.launch.py: the head-on target of config/demo.yaml.
# Parameters: garrt_ais_sim/traffic_node.py PARAMETERS.
traffic_node:
  ros__parameters:
    targets_yaml: |
      - {mmsi: 219000001, lat: 55.50141, lon: 10.51646, course_deg: 265, speed_kn: 8, length_m: 100}
    origin_lat: 55.5
    origin_lon: 10.5
    seed: 1
    position_noise_m: 0.0
    dropout_probability: 0.0
