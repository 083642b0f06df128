# What the navigation asks of the emulated vehicle in one navigation tick: a setpoint and optional arming and mode
# requests. The navigation publishes exactly one per tick; in lock-step simulation the emulator advances past the
# tick only after it has applied this command.
uint8 SETPOINT_NONE=0       # keep the previous setpoint
uint8 SETPOINT_POSITION=1   # track `position` at zero velocity
uint8 SETPOINT_VELOCITY=2   # track `velocity`
int8 ARM_NO_CHANGE=-1
int8 DISARM=0
int8 ARM=1

std_msgs/Header header              # stamp: the navigation tick (simulated time) this command belongs to
uint8 setpoint_type                 # one of the SETPOINT_* constants
geometry_msgs/Point position        # ENU position setpoint in the map frame, metres
geometry_msgs/Vector3 velocity      # ENU velocity setpoint, metres per second
float64 yaw_rad                     # yaw setpoint, radians
int8 arm_request                    # ARM_NO_CHANGE, DISARM or ARM
string mode_request                 # requested flight mode name; empty for no change
