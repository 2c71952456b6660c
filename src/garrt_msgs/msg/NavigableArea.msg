# Water deep enough for the own ship by the under-keel rule (charted depth + water level >=
# draught + squat + survey uncertainty + clearance), in the local "map" frame, with its
# constrained Delaunay triangulation (used for uniform sampling).
std_msgs/Header header      # frame_id "map"
float64 origin_latitude     # [deg] WGS84 latitude of the map-frame origin
float64 origin_longitude    # [deg] WGS84 longitude of the map-frame origin
float64 draught             # [m] draught the area was made for
float64 clearance           # [m] under-keel clearance (margin) the area was made for
float64 area                # [m^2] total navigable area

# Polygon rings, flattened: ring i has ring_lengths[i] points starting after the previous ring
# (closed implicitly: the first point is not repeated at the end).
# ring_is_hole[i] is true for interior rings (land, shoals, hazards) of the preceding exterior ring.
float64[] ring_north        # [m]
float64[] ring_east         # [m]
uint32[] ring_lengths
bool[] ring_is_hole

# Triangulation: vertices and triangles as vertex index triples.
float64[] vertex_north      # [m]
float64[] vertex_east       # [m]
uint32[] triangles          # 3 indices per triangle, row-major

string source               # the charts it was made from
string under_keel           # the under-keel terms applied, e.g. "charted depth + water level 1.2 >= draught 9.5 + ... m"
