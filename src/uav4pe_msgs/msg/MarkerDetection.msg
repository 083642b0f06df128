# One ArUco marker found in a camera image (an element of MarkerDetectionArray).

int32 marker_id                  # ArUco id in the vision node's dictionary (DICT_5X5_250 by default)
bool is_target                   # true when marker_id is the mission's target id (0 by default)
float32[8] corners_px            # image pixels x0, y0, x1, y1, x2, y2, x3, y3 of the marker's top-left, top-right,
                                 # bottom-right and bottom-left corners (OpenCV pixel convention)
bool located                     # true when the fields below are valid: a pose matched the image in time and the
                                 # marker's size cast on the ground was plausible
geometry_msgs/Point position     # marker centre in the map frame (ENU), metres; z is the ground height
int32 cell_row                   # map cell holding the marker centre, row index (geometry of uav4pe_navigation)
int32 cell_col                   # map cell holding the marker centre, column index
float32 ground_side_m            # mean side of the marker cast onto the ground plane, metres (0.2 m printed)
