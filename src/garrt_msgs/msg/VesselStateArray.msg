# A set of vessels observed at one time, e.g. all current target tracks.
std_msgs/Header header      # frame_id "map"
VesselState[] vessels
