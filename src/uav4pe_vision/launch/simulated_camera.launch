<!-- The emulated downward camera (uav4pe_environments camera node) over the map and the vision node on its images,
     for the emulated modes: included by uav4pe_navigation/launch/mission.launch when vision:=true.
     The camera renders the vehicle's status (once per navigation tick) at `rate` frames per second of sim time,
     from the camera mount it reads in tf2 (body_frame -> camera_frame, the hardware manifest's); the vision node
     finds each frame's camera pose in tf2 at the frame's stamp. Names are relative (a mission namespace holds them). -->
<launch>
  <arg name="map" default="map-16A" doc="map name or file (the same as the navigation's)"/>
  <arg name="rate" default="5" doc="camera frames per second of sim time"/>
  <arg name="vehicle_status" default="uavasr/status" doc="the vehicle owner's status topic (position and yaw)"/>
  <arg name="seed" default="0" doc="seed of the ground texture and the pixel noise"/>
  <arg name="max_frame_age_s" default="2.0" doc="the vision node drops frames older than this (sim seconds)"/>
  <arg name="body_frame" default="base_link" doc="the UAV's tf frame"/>
  <arg name="camera_frame" default="camera_optical" doc="the camera's tf frame (the frame_id of the images)"/>

  <node pkg="uav4pe_environments" type="camera" name="camera" output="log">
    <param name="map" value="$(arg map)"/>
    <param name="rate_hz" value="$(arg rate)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="pose_source" value="vehicle_status"/>
    <param name="body_frame" value="$(arg body_frame)"/>
    <param name="frame_id" value="$(arg camera_frame)"/>
    <remap from="vehicle_status" to="$(arg vehicle_status)"/>
  </node>

  <include file="$(find uav4pe_vision)/launch/vision.launch">
    <arg name="image" value="camera/image_raw"/>
    <arg name="camera_info" value="camera/camera_info"/>
    <arg name="camera_frame" value="$(arg camera_frame)"/>
    <arg name="max_frame_age_s" value="$(arg max_frame_age_s)"/>
  </include>
</launch>
