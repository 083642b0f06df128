<!-- The emulated downward camera (uav4pe_environments camera node) over the map and the vision node on its images,
     for the simulation mode: included by uav4pe_navigation/launch/simulation.launch when vision:=true.
     The camera renders the emulator's state (/uavasr/status, once per navigation tick) at `rate` frames per second
     of sim time and republishes the pose of each frame on /camera/pose, which the vision node uses. -->
<launch>
  <arg name="map" default="map-16A" doc="map name or file (the same as the navigation's)"/>
  <arg name="rate" default="5" doc="camera frames per second of sim time"/>
  <arg name="vehicle_status" default="/uavasr/status" doc="the emulator's status topic (position and yaw)"/>
  <arg name="seed" default="0" doc="seed of the ground texture and the pixel noise"/>
  <arg name="max_frame_age_s" default="2.0" doc="the vision node drops frames older than this (sim seconds)"/>

  <node pkg="uav4pe_environments" type="camera" name="camera" output="log">
    <param name="map" value="$(arg map)"/>
    <param name="rate_hz" value="$(arg rate)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="pose_source" value="vehicle_status"/>
    <remap from="vehicle_status" to="$(arg vehicle_status)"/>
  </node>

  <include file="$(find uav4pe_vision)/launch/vision.launch">
    <arg name="image" value="/camera/image_raw"/>
    <arg name="camera_info" value="/camera/camera_info"/>
    <arg name="pose" value="/camera/pose"/>
    <arg name="max_frame_age_s" value="$(arg max_frame_age_s)"/>
  </include>
</launch>
