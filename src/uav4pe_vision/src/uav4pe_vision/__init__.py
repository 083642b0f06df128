"""Vision core: pure functions on numpy images (surface type from HSV thresholds, ArUco detection, marker
ground position from the pose and the camera model). Only the node module imports rospy."""
