# Normalised kernel density of historical AIS positions ("collective navigation experience")
# on a regular grid in the local "map" frame.
std_msgs/Header header      # frame_id "map"
float64 origin_latitude     # [deg] WGS84 latitude of the map-frame origin
float64 origin_longitude    # [deg] WGS84 longitude of the map-frame origin
float64 north0              # [m] north of the centre of cell (row 0, col 0)
float64 east0               # [m] east of the centre of cell (row 0, col 0)
float64 resolution          # [m] cell size, equal along north and east
uint32 rows                 # cells along north
uint32 cols                 # cells along east
float32[] values            # [-] row-major (row = north index), normalised so that max = 1
float64 bandwidth_north     # [m] Gaussian kernel standard deviation along north
float64 bandwidth_east      # [m] Gaussian kernel standard deviation along east
float64 min_draught         # [m] only vessels with draught >= this contributed
uint64 positions            # number of AIS positions used
