"""Navigation core: map/world geometry, the exploration strategy, the non-blocking action executor, the safety
monitor, the vehicle interface and the MAVLink autopilot link. Only the node modules import rospy."""
