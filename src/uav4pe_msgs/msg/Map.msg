# The exploration grid, published latched by the navigation node and updated as cells are explored.
# Row r, column c is stored at cells[r * width + c]. Row 0 is the first line of the map file. The start cell lies
# at the world origin; a row increase is -x and a column increase is -y in the ENU map frame.

# Cell codes (the original's numeric codes)
int8 TARGET=2       # unexplored cell holding the target (an ArUco marker standing for a biosignature)
int8 UNEXPLORED=1   # explorable cell not yet visited
int8 SAFE=0         # safe landing area; may be flown over, never an exploration goal
int8 EXPLORED=-1    # explorable cell already visited
int8 BOUNDARY=-2    # map boundary; never entered
int8 DANGEROUS=-3   # dangerous area; may be flown over, never landed on

std_msgs/Header header        # stamp: ROS time of this version; frame_id: the map frame ("map")
string name                   # map name, e.g. "map-16A"
uint32 width                  # number of columns
uint32 height                 # number of rows
float64 cell_size_m           # edge length of a square cell, metres (0.25 in the published maps)
geometry_msgs/Pose origin     # pose of the centre of cell (0, 0) in the map frame, metres
int8[] cells                  # height * width cell codes, row-major
uint32 start_row              # row of the start (take-off) cell
uint32 start_col              # column of the start (take-off) cell
