# Overtaking (COLREGs rule 13) in the deep channel of Chesapeake Bay off Cove Point (NOAA ENC US4MD81M).
# A deep-draught ship northbound at 14 kn comes up from astern of a slower ship on the same course and
# overtakes it on either side, keeping out of its comfort zone. Navigable: DRVAL1 >= 9.5 + 0.5 m.
name: chesapeake_overtaking
chart:
  cells: [../../shared/data/enc/US4MD81M/US4MD81M.000]
  clearance_m: 0.5
  # The paper's rule, DRVAL1 >= draught + clearance. With the cell's zones of confidence (M_QUAL: A2
  # on much of the 10.9 m contour, +/- 1.2 m) this draught would not reach the goal.
  survey_uncertainty: false
  geofilter: [-76.50, 38.66, -76.38, 38.84]   # the stretch of channel the encounter happens in
  simplify_m: 10
own_ship: {lat: 38.69096, lon: -76.44089, course_deg: 0, speed_kn: 14, length_m: 180,
           draught_m: 9.5, turning_radius_m: 500}
goal: {lat: 38.80807, lon: -76.43527}
targets:
  - {mmsi: 219000002, lat: 38.71348, lon: -76.44034, course_deg: 0, speed_kn: 6, length_m: 150}
planner: {w1: 1.0, w2: 1.0, time_budget_s: 1.0, max_iterations: 20000, step_m: 300, seed: 1}
