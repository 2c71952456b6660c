# Head-on (COLREGs rule 14) in the deep channel of Chesapeake Bay off Cove Point (NOAA ENC US4MD81M).
# A deep-draught ship northbound meets a southbound ship on a nearly reciprocal course; both alter to
# starboard and pass port to port. Navigable: DRVAL1 >= 9.5 m draught + 0.5 m clearance.
name: chesapeake_head_on
chart:
  cells: [../../shared/data/enc/US4MD81M/US4MD81M.000]
  clearance_m: 0.5
  # The paper's rule, DRVAL1 >= draught + clearance. With the cell's zones of confidence (M_QUAL: A2
  # on much of the 10.9 m contour, +/- 1.2 m) this draught would not reach the goal.
  survey_uncertainty: false
  geofilter: [-76.50, 38.66, -76.38, 38.84]   # the stretch of channel the encounter happens in
  simplify_m: 10
own_ship: {lat: 38.69997, lon: -76.44090, course_deg: 0, speed_kn: 12, length_m: 180,
           draught_m: 9.5, turning_radius_m: 500}
goal: {lat: 38.80807, lon: -76.44103}
nominal_route: [{lat: 38.69997, lon: -76.44090}, {lat: 38.80807, lon: -76.44103}]
targets:
  - {mmsi: 219000001, lat: 38.76303, lon: -76.43983, course_deg: 180, speed_kn: 10, length_m: 200}
planner: {w1: 1.0, w2: 1.0, time_budget_s: 1.0, max_iterations: 20000, step_m: 300, seed: 1}
