# Settings of the vision node (uav4pe_vision.config documents every key). The values are the defaults: the
# emulator's camera (the original Gazebo oak_d_RGB: 256x192, hfov 1.166746 rad) and the colour boxes calibrated on
# the emulator's ground with `python -m uav4pe_vision.calibrate`. The camera's place on the UAV is the tf2 mount
# (base_link -> camera_optical, from the hardware manifest), not a setting here. For a real camera, set transport
# and let camera_info provide the model; calibrate the colour boxes on the real ground (README: "A real camera") and load
# the calibration file after this one (vision.launch surface:=FILE). The marker detector's sizes are relative to
# the image, so they serve any resolution.
transport: raw              # raw (sensor_msgs/Image) | compressed (sensor_msgs/CompressedImage)
max_frame_age_s: 0.5        # drop frames older than this (ROS time) instead of processing them late
tf_wait_s: 0.2              # wall seconds a frame waits for tf2 to have the camera's pose at its stamp
camera_frame: ""            # the camera's tf frame ("": each image's frame_id; the mission sets camera_optical)
map_frame: map
annotated_rate_hz: 5.0      # annotated jpeg images per second at most (only while someone subscribes)
jpeg_quality: 80
use_camera_info: true       # take the camera model from camera_info once it arrives
width_px: 256               # camera model until camera_info arrives
height_px: 192
hfov_rad: 1.166746
ground_z_m: 0.0
cell_size_m: 0.25
start_cell: [8, 8]
surface:
  roi_fraction: 0.3               # central window: 30 % of the width and height (about 0.47 x 0.36 m at 1.2 m)
  dangerous_min_fraction: 0.2     # DANGEROUS when at least 20 % of the window is red
  safe_min_fraction: 0.6          # SAFE when at least 60 % is green (and less than 20 % red)
  analysis_width_px: 128          # colours are read on the image reduced (integer factor) to about this width
  # OpenCV HSV: hue 0..179 (low > high wraps through 0), saturation and value 0..255. Any colour in neither box
  # (a reddish-brown soil such as RGB 150,75,45 is hue 9) is UNKNOWN.
  red: {hue: [174, 3], saturation: [175, 242], value: [48, 255]}
  green: {hue: [57, 69], saturation: [131, 203], value: [38, 255]}
markers:
  dictionary: DICT_5X5_250
  target_id: 0
  marker_length_m: 0.2
  size_tolerance: 0.5
  subpixel: true
  detection_width_px: 320         # wider images are searched reduced to about this width (corners refined on the
                                  # full image); 0 searches the full image
  threshold_window_min_rate: 0.012  # adaptive-threshold windows, fractions of the searched width (3, 13 and 23 px
  threshold_window_max_rate: 0.09   # at 256 px wide, 3, 15 and 27 px at 320)
  threshold_window_count: 3
  min_perimeter_rate: 0.1         # smallest marker perimeter, fraction of the searched image's larger side
