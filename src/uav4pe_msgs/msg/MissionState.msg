# The navigation's view of the mission, published by the navigation node (uav4pe_navigation) after every
# navigation tick (5 Hz of ROS time by default). The planner takes `flight_state` as its observation.

# Flight states (the POMDP's states; the original's status codes 0..4)
uint8 LANDED=0        # on the ground, disarmed or idle
uint8 HOVERING=1      # airborne, holding position
uint8 EXPLORING=2     # airborne at the exploring altitude, moving cell by cell along the strategy
uint8 INSPECTING=3    # airborne at the inspecting altitude over the current cell
uint8 LANDING=4       # flying to a safe cell and descending

std_msgs/Header header    # stamp: ROS time of the tick's vehicle state; frame_id: the map frame ("map")
uint8 flight_state        # one of the flight-state constants above
int32 cell_row            # current map cell, row index (0 = first row of the map file)
int32 cell_col            # current map cell, column index (0 = first column of the map file)
float64 altitude_m        # height above the ground in metres (ENU z)
float64 explored_fraction # explored explorable cells / explorable cells of the initial map, 0..1
bool target_found         # true once the target cell was reached (or the marker detected)
float64 battery_fraction  # remaining battery charge, 0..1
uint32 takeoff_count      # take-offs so far in this mission
uint32 command_count      # planner commands received so far in this mission
bool emergency            # true while a failsafe (low battery, link loss, planner loss, geofence) is active
string emergency_reason   # human-readable reason of the failsafe; empty when emergency is false
float64 mission_time_s    # mission time of the tick, seconds: ROS time - mission_start, on the navigation's tick grid
time mission_start        # ROS time of mission time 0: 0 on the emulated modes' /clock; in real mode (wall clock)
                          # the first tick's stamp. The planner schedules its decisions from it.
float64 tick_period_s     # the navigation tick (1 / loop rate), seconds of mission time
int8 surface_type         # ground under the UAV seen by the camera (uav4pe_msgs/SurfaceObservation codes: 0 safe,
                          # 1 unknown, -3 dangerous); 1 while no camera frame has been seen
geometry_msgs/Point target_position  # where the target was found, map frame (ENU), metres: the marker's ground fix
                                     # (target_detection vision) or the target cell's centre (position); zeros
                                     # until target_found
