# The emulated vehicle's full state, published by the emulator at every navigation tick (5 Hz of ROS time by
# default). In lock-step simulation the navigation runs one tick per message, so it sees exactly the state the
# headless simulator would.
std_msgs/Header header              # stamp: simulated time of the state; frame_id: "map"
geometry_msgs/Point position        # ENU position in the map frame, metres
geometry_msgs/Vector3 velocity      # ENU velocity, metres per second
float64 yaw_rad                     # heading, radians, counter-clockwise from +x (east)
bool armed                          # true while the motors are armed
string mode                         # PX4 flight mode (uav4pe_environments.vocabulary): "OFFBOARD", "AUTO.LAND", "POSCTL", ...
bool landed                         # true when on the ground (altitude 0)
float64 battery_fraction            # remaining battery charge, 0..1
float64 armed_time_s                # total seconds armed since the emulator started
bool link_lost                      # true while the autopilot link is lost (MAVLink bridge); the emulator never sets it
