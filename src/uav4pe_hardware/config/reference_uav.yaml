# The UAV4PE reference UAV (paper section 4, Figures 7-9): the vehicle of the 2022 real-world experiments.
# Read by uav4pe_hardware.manifest.load_manifest(); every key is required unless marked optional.
name: UAV4PE reference quadrotor (S300)
airframe:
  frame: S300                 # 300 mm class quadrotor frame
  type: quadrotor
  max_takeoff_mass_kg: 2.0    # "under 2 kg" with battery and payload
propulsion:
  motors: {count: 4, type: brushless, kv: 1400}
  escs: {count: 4, continuous_current_a: 20}
autopilot:
  board: mRo Pixracer R15
  px4_target: px4_fmu-v4      # FMUv4
  firmware: PX4
  firmware_version: 1.11.3
  parameters: px4_params.yaml  # the offboard + motion-capture parameter set, next to this file
companion:
  board: Raspberry Pi 4 model B
  os: Ubuntu MATE 20.04
  ros: Noetic
camera:
  model: Luxonis OAK-D Lite (fixed focus)
  mount: body, looking down, no gimbal (fixed focus tolerates vibration)
  # The static base_link -> camera_optical transform of the tf tree (every mode; the emulated camera and the
  # headless simulator use it too). Measure it on the UAV: the optical centre relative to the body origin that the
  # motion capture tracks, in body axes (FLU), and the turn of the image top from the forward direction.
  offset_body_m: [0.0, 0.0, 0.0]
  yaw_body_rad: 0.0
payload:
  - {model: Pimoroni Enviro+, bus: I2C, measures: [temperature, pressure, humidity, light, gas]}
battery:
  chemistry: LiPo
  cells: 3
  capacity_mah: 4000
  voltage_range_v: [10.5, 12.6]   # normal operating range (3S)
  endurance_min: 10               # "up to 10 min of flight endurance"
link:                             # companion <-> autopilot serial link (UART)
  companion_device: /dev/ttyAMA0  # the Pi 4 primary UART (disable the Bluetooth overlay to free it)
  autopilot_port: TELEM2
  baud: 921600
  protocol: MAVLink 2
  px4_instance_mode: onboard
  fcu_url: /dev/ttyAMA0:921600
localisation:
  system: Vicon motion capture (OptiTrack also used), via a VRPN/Vicon ROS bridge
  pose_topic: /vrpn_client_node/uav/pose   # geometry_msgs/PoseStamped, ENU; the real.launch default
  min_pose_rate_hz: 30
  flying_area_m: [4.0, 4.0]
preflight:                        # thresholds of uav4pe-preflight (each can be overridden on the command line)
  min_battery_fraction: 0.6
  min_mocap_rate_hz: 30.0
  max_mocap_age_s: 0.2
  start_cell_tolerance_m: 0.125   # half a 0.25 m cell around the start cell (the world origin)
  max_start_height_m: 0.3
  max_estimate_to_mocap_m: 0.15   # the autopilot's local position must agree with the motion capture
  sample_s: 2.0
