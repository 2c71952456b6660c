# density_node for the node suite over the synthetic strait. It needs AIS history: make one with
# `garrt traffic --synthetic --out strait_traffic.nmea` and pass it as
# `ais_paths: [/abs/path/strait_traffic.nmea]` (or a ready grid as `grid_paths: [grid.npz]`);
# without either it reports an error on /diagnostics and the planner plans without density.
# Parameters: garrt_planner/nodes/density_node.py PARAMETERS; bandwidth_m, resolution_m and the SOG
# range default to DensityParams' (garrt_planner/density/params.py).
density_node:
  ros__parameters:
    bbox: [10.40, 55.46, 10.60, 55.54]   # the strait, deg: lon_min, lat_min, lon_max, lat_max
    origin_lat: 55.5
    origin_lon: 10.5
    draught_classes: [0.0, 8.0]
