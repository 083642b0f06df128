# UAV4PE navigation settings (defaults; see uav4pe_navigation/config.py for every key).
# The paper's exploration strategy and a battery that drains in flight (600 s endurance) and charges on the ground.
strategy: paper
pose_cell: measured
loop_rate_hz: 5.0
altitudes: {explore_m: 1.2, inspect_m: 0.7, landed_below_m: 0.3}
flight_goals:
  velocity_horizontal_m_s: 1.0
  velocity_vertical_m_s: 1.0
  position_radius_m: 0.25
  goal_timeout_s: 10.0
  takeoff_delay_s: 3.0
  arm_timeout_s: 5.0
  land_alignment_radius_m: 0.05
  touchdown_timeout_s: 10.0
# the emergency landing's reserve (uav4pe_navigation/reserve.py): never below critical_fraction
battery_safety: {critical_fraction: 0.10, resume_fraction: 0.30, reserve_margin: 1.5}
battery:
  model: draining
  initial_fraction: 1.0
  flight_endurance_s: 600.0
  charge_time_s: 1200.0
dynamics: {rate_hz: 50.0, w0_xy: 1.0, w0_z: 1.0, max_vel_xy: 2.5, max_vel_z: 1.0, auto_disarm_height_m: 0.2}
target_detection: position   # position (reach the target cell) | vision (the camera sees its marker)
