# Head-on (rule 14) in the embedded synthetic strait: an eastbound deep-draught ship in the deep
# channel meets a westbound ship keeping to the north side of it; both pass port to port.
name: synthetic_head_on
chart:
  synthetic: strait
  clearance_m: 0.5
own_ship: {lat: 55.50156, lon: 10.42404, course_deg: 90, speed_kn: 12, length_m: 180,
           draught_m: 9.0, turning_radius_m: 400}
goal: {lat: 55.49839, lon: 10.57595}
targets:
  - {mmsi: 219100001, lat: 55.50383, lon: 10.52374, course_deg: 270, speed_kn: 10, length_m: 100}
planner: {w1: 1.0, w2: 1.0, time_budget_s: 1.0, max_iterations: 20000, step_m: 300, seed: 1}
