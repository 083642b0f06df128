<!-- The vision node on any camera. Examples:
       emulator:  roslaunch uav4pe_vision vision.launch                       (/camera/image_raw, /uavasr/pose)
       OAK-D:     roslaunch uav4pe_vision vision.launch transport:=compressed image:=/oak_d_RGB/image_raw/compressed
                  camera_info:=/oak_d_RGB/camera_info pose:=/mavros/local_position/pose
     Outputs: /uav4pe_vision/surface, /uav4pe_vision/markers, /uav4pe_vision/image/compressed (annotated). -->
<launch>
  <arg name="image" default="/camera/image_raw" doc="image topic (sensor_msgs/Image, or CompressedImage with transport:=compressed)"/>
  <arg name="transport" default="raw" doc="raw | compressed"/>
  <arg name="camera_info" default="/camera/camera_info" doc="sensor_msgs/CameraInfo topic of the camera"/>
  <arg name="pose" default="/uavasr/pose" doc="geometry_msgs/PoseStamped of the UAV in the map frame"/>
  <arg name="config" default="$(find uav4pe_vision)/config/vision.yaml" doc="vision settings (YAML)"/>
  <arg name="surface" default="" doc="a camera's colour calibration (python -m uav4pe_vision.calibrate --write FILE), loaded over config"/>
  <arg name="max_frame_age_s" default="0.5" doc="drop frames older than this (ROS time); raise it for fast sim time"/>
  <arg name="output" default="log" doc="screen | log"/>

  <node pkg="uav4pe_vision" type="vision" name="uav4pe_vision" output="$(arg output)">
    <rosparam command="load" file="$(arg config)"/>
    <rosparam if="$(eval arg('surface') != '')" command="load" file="$(arg surface)"/>
    <param name="transport" value="$(arg transport)"/>
    <param name="max_frame_age_s" value="$(arg max_frame_age_s)"/>
    <remap from="image" to="$(arg image)"/>
    <remap from="camera_info" to="$(arg camera_info)"/>
    <remap from="pose" to="$(arg pose)"/>
  </node>
</launch>
