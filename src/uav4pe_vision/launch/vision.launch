<!-- The vision node on any camera; the camera's pose at each image stamp comes from tf2 (map -> camera_frame).
     Examples (names are relative: inside a mission's namespace they resolve in it):
       emulator:  roslaunch uav4pe_vision vision.launch                       (camera/image_raw, frame camera_optical)
       OAK-D:     roslaunch uav4pe_vision vision.launch transport:=compressed image:=/oak_d_RGB/image_raw/compressed
                  camera_info:=/oak_d_RGB/camera_info camera_frame:=camera_optical surface:=calib/surface.yaml
     Outputs: uav4pe_vision/surface, uav4pe_vision/markers, uav4pe_vision/image (+ /compressed; annotated). -->
<launch>
  <arg name="image" default="camera/image_raw" doc="image topic (sensor_msgs/Image, or CompressedImage with transport:=compressed)"/>
  <arg name="transport" default="raw" doc="raw | compressed"/>
  <arg name="camera_info" default="camera/camera_info" doc="sensor_msgs/CameraInfo topic of the camera"/>
  <arg name="camera_frame" default="" doc="the camera's tf frame (empty: the images' frame_id)"/>
  <arg name="map_frame" default="map" doc="the frame of the marker positions"/>
  <arg name="config" default="$(find uav4pe_vision)/config/vision.yaml" doc="vision settings (YAML)"/>
  <arg name="surface" default="" doc="a camera's colour calibration (python -m uav4pe_vision.calibrate --write FILE), loaded over config"/>
  <arg name="max_frame_age_s" default="0.5" doc="drop frames older than this (ROS time); raise it for fast sim time"/>
  <arg name="output" default="log" doc="screen | log"/>

  <node pkg="uav4pe_vision" type="vision" name="uav4pe_vision" output="$(arg output)">
    <rosparam command="load" file="$(arg config)"/>
    <rosparam if="$(eval arg('surface') != '')" command="load" file="$(arg surface)"/>
    <param name="transport" value="$(arg transport)"/>
    <param name="max_frame_age_s" value="$(arg max_frame_age_s)"/>
    <param name="camera_frame" value="$(arg camera_frame)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <remap from="image" to="$(arg image)"/>
    <remap from="camera_info" to="$(arg camera_info)"/>
  </node>
</launch>
