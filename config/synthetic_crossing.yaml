# Crossing (rule 15) in the embedded synthetic strait: a small northbound ship crosses the strait
# from the own ship's starboard side; the own ship gives way and passes astern of it.
name: synthetic_crossing
chart:
  synthetic: strait
  clearance_m: 0.5
own_ship: {lat: 55.50156, lon: 10.42404, course_deg: 90, speed_kn: 12, length_m: 180,
           draught_m: 9.0, turning_radius_m: 400}
goal: {lat: 55.49839, lon: 10.57595}
targets:
  - {mmsi: 219100003, lat: 55.47844, lon: 10.50000, course_deg: 0, speed_kn: 6, length_m: 60}
planner: {w1: 1.0, w2: 1.0, time_budget_s: 1.0, max_iterations: 20000, step_m: 300, seed: 1}
