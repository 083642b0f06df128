"""Environments core: the map file format and the shipped maps, the uavasr-style dynamics, battery models,
the camera renderer and the PX4-behaving MAVLink emulator. Only the node modules import rospy."""
