# PX4 parameters for offboard flight with a companion computer on TELEM2 and motion capture as the only position
# source (no GPS), for the reference UAV (PX4 1.11.3 on a Pixracer R15, FMUv4).
# Names are PX4 1.11's; where later releases renamed a parameter, `v1_14` gives the new name and value.
# Load them with QGroundControl (Vehicle Setup > Parameters) or MAVProxy (`param set NAME VALUE`) and reboot.
# Read by uav4pe_hardware.manifest.load_px4_params(); each entry: value, and why.
# Always check the values against the parameter reference of the firmware actually flashed.
parameters:
  # --- the companion link: MAVLink 2, onboard mode, 921600 baud on TELEM2
  MAV_1_CONFIG: {value: 102, why: "MAVLink instance 1 on TELEM2 (102 = TELEM 2)"}
  MAV_1_MODE: {value: 2, why: "Onboard: the stream set a companion computer needs (attitude, local position)"}
  MAV_1_RATE: {value: 0, why: "0 = half the maximum for the baud rate"}
  MAV_1_FORWARD: {value: 0, why: "do not forward the companion's traffic to other links"}
  SER_TEL2_BAUD: {value: 921600, why: "matches the companion's /dev/ttyAMA0:921600"}
  MAV_PROTO_VER: {value: 2, why: "MAVLink 2 only"}
  # --- offboard
  COM_OF_LOSS_T: {value: 0.5, why: "seconds without setpoints before the offboard-loss failsafe"}
  COM_OBL_ACT: {value: 0, why: "offboard loss without RC: land (0 = Land mode)", v1_14: "COM_OBL_RC_ACT"}
  COM_OBL_RC_ACT: {value: 4, why: "offboard loss with RC: land (4 = Land mode); the safety pilot can take over"}
  COM_RC_IN_MODE: {value: 0, why: "RC transmitter of the safety pilot required (use 4 only for RC-less tests)"}
  COM_RCL_EXCEPT: {value: 4, why: "bit 2: do not trigger RC-loss failsafe while in offboard"}
  COM_ARM_WO_GPS: {value: 1, why: "allow arming without GPS (indoor, motion capture only)"}
  COM_DISARM_LAND: {value: 2.0, why: "auto-disarm 2 s after landing (the navigation waits for this disarm)"}
  COM_DISARM_PRFLT: {value: 10.0, why: "auto-disarm 10 s after an arm without take-off"}
  NAV_DLL_ACT: {value: 0, why: "GCS data-link loss: no action (the companion, not a GCS, flies the mission)"}
  NAV_RCL_ACT: {value: 2, why: "RC loss (outside offboard): land", v1_14: "NAV_RCL_ACT 3 = Land"}
  # --- estimator: motion capture (vision) for position and yaw, vision height, no GPS, no magnetometer yaw
  EKF2_AID_MASK: {value: 24, why: "bit 3 vision position + bit 4 vision yaw", v1_14: "EKF2_EV_CTRL 11 (pos xy+z, yaw), EKF2_GPS_CTRL 0"}
  EKF2_HGT_MODE: {value: 3, why: "height from vision", v1_14: "EKF2_HGT_REF 3"}
  EKF2_EV_DELAY: {value: 50.0, why: "ms, motion capture latency through VRPN, the bridge and the link"}
  EKF2_EVP_NOISE: {value: 0.05, why: "m, vision position noise floor"}
  EKF2_EVA_NOISE: {value: 0.05, why: "rad, vision yaw noise floor"}
  EKF2_EV_POS_X: {value: 0.0, why: "m, mocap marker centre offset from the IMU (measure on the vehicle)"}
  EKF2_EV_POS_Y: {value: 0.0, why: "m"}
  EKF2_EV_POS_Z: {value: 0.0, why: "m"}
  EKF2_MAG_TYPE: {value: 5, why: "magnetometer not used for yaw (indoor steel distorts it); 5 = None"}
  # --- battery: 4000 mAh 3S LiPo
  BAT_N_CELLS: {value: 3, why: "3S", v1_14: "BAT1_N_CELLS"}
  BAT_CAPACITY: {value: 4000.0, why: "mAh", v1_14: "BAT1_CAPACITY"}
  BAT_V_CHARGED: {value: 4.2, why: "V per cell, full", v1_14: "BAT1_V_CHARGED"}
  BAT_V_EMPTY: {value: 3.5, why: "V per cell, empty", v1_14: "BAT1_V_EMPTY"}
  BAT_LOW_THR: {value: 0.15, why: "low-battery warning; arming is refused below it"}
  BAT_CRIT_THR: {value: 0.07, why: "critical level: land"}
  BAT_EMERGEN_THR: {value: 0.05, why: "emergency level"}
  COM_LOW_BAT_ACT: {value: 2, why: "land at the critical level (the navigation lands first, at 10 %)"}
  # --- a conservative flight envelope for a 4 m x 4 m indoor arena
  MPC_XY_VEL_MAX: {value: 1.5, why: "m/s; the navigation flies at 1 m/s"}
  MPC_Z_VEL_MAX_UP: {value: 1.0, why: "m/s"}
  MPC_Z_VEL_MAX_DN: {value: 0.7, why: "m/s"}
  MPC_LAND_SPEED: {value: 0.5, why: "m/s final descent"}
  MPC_TKO_SPEED: {value: 1.0, why: "m/s take-off climb"}
  GF_ACTION: {value: 3, why: "autopilot geofence breach: return (the companion's own geofence lands first)"}
  GF_MAX_HOR_DIST: {value: 3.0, why: "m from home, just outside the 4 m x 4 m area"}
  GF_MAX_VER_DIST: {value: 2.5, why: "m above home"}
