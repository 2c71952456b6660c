# One waypoint W_i = (N_i, E_i, R_i) for a track controller, in the local "map" frame.
float64 north               # [m] north of the map-frame origin
float64 east                # [m] east of the map-frame origin
float64 acceptance_radius   # [m] the wheel-over distance of its turn (see WaypointSequence)
