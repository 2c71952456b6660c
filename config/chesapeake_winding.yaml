# A winding channel of Chesapeake Bay's eastern shore (NOAA ENC US4MD81M, 38.85 N 76.23 W): water of
# at least 5 m draught + 0.5 m clearance, 150-400 m wide between its banks, bending through about
# 270 degrees in 10 km. A 120 m ship with a 300 m turning radius is bound inward; no other traffic.
name: chesapeake_winding
chart:
  cells: [../../shared/data/enc/US4MD81M/US4MD81M.000]
  clearance_m: 0.5
  geofilter: [-76.345, 38.78, -76.18, 38.905]   # the channel and the water it branches from
  simplify_m: 10
own_ship: {lat: 38.88149, lon: -76.26092, course_deg: 100, speed_kn: 10, length_m: 120,
           draught_m: 5.0, turning_radius_m: 300}
goal: {lat: 38.85170, lon: -76.19874}
planner: {w1: 1.0, w2: 1.0, time_budget_s: 1.0, max_iterations: 20000, step_m: 300, seed: 1}
