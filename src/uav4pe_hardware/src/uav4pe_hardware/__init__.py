"""Hardware: the reference UAV manifest, the documented PX4 parameters and the preflight check of a live
autopilot link."""
