# Overtaking (rule 13) in the embedded synthetic strait: the own ship comes up from astern of a
# slow eastbound ship in the deep channel and overtakes it where the channel widens.
name: synthetic_overtaking
chart:
  synthetic: strait
  clearance_m: 0.5
own_ship: {lat: 55.50156, lon: 10.42404, course_deg: 90, speed_kn: 14, length_m: 180,
           draught_m: 9.0, turning_radius_m: 400}
goal: {lat: 55.49839, lon: 10.57595}
targets:
  - {mmsi: 219100002, lat: 55.49751, lon: 10.47627, course_deg: 90, speed_kn: 5, length_m: 80}
planner: {w1: 1.0, w2: 1.0, time_budget_s: 1.0, max_iterations: 20000, step_m: 300, seed: 1}
