<!-- UAV4PE real mode: the mission (mission.launch) on the reference UAV (uav4pe_hardware) over its serial MAVLink
     link, on the wall clock.
       roslaunch uav4pe_navigation real.launch map:=map-16A conf:=conf7.1 mocap_topic:=/vrpn_client_node/uav/pose
     Every node runs on ROS time = wall time (/use_sim_time false, no /clock): the motion-capture bridge (VRPN /
     Vicon) and the camera driver, started separately and before or after this launch, stamp in the same time as
     the mission. The navigation keeps the mission time as an offset from its first tick (MissionState.mission_start),
     from which the planner schedules its decisions.
     The MAVLink bridge first runs the preflight check (heartbeat, mode, battery, motion capture at >= 30 Hz, UAV
     in the start cell, estimator) and ends the launch unless the flight is cleared. Then it forwards every
     motion-capture pose to PX4 as VISION_POSITION_ESTIMATE (ENU -> NED), publishes the UAV's tf frame from PX4's
     estimate, keeps the UAV inside the geofence (a breach lands and blocks take-off), and listens to the emergency
     stop: `rostopic pub -1 /uav4pe/emergency_stop std_msgs/Empty` lands now; a second message disarms. The
     navigation lands on a low battery and refuses take-off until the battery is charged above its resume level.
     The vision node looks the camera up in tf2 (map -> camera_optical: the bridge's pose and the manifest's camera
     mount) at each image's stamp. The serial device and any network endpoint come only from these arguments. -->
<launch>
  <arg name="uav" default="/" doc="namespace of the mission's nodes, topics and tf frames (/: none)"/>
  <arg name="fcu_url" default="/dev/ttyAMA0:921600" doc="companion side of the link: serial device:baud (or udp/tcp URL)"/>
  <arg name="mocap_topic" default="/vrpn_client_node/uav/pose" doc="geometry_msgs/PoseStamped of the UAV (ENU, map frame)"/>
  <arg name="camera_topic" default="/oak_d_RGB/image_raw/compressed" doc="camera image topic for the vision node"/>
  <arg name="camera_transport" default="compressed" doc="raw | compressed"/>
  <arg name="camera_info_topic" default="/oak_d_RGB/camera_info"/>
  <arg name="vision" default="true" doc="start the vision node on camera_topic; the camera finds the target (target_detection vision)"/>
  <arg name="vision_surface" default="" doc="the camera's colour calibration (python -m uav4pe_vision.calibrate --write FILE)"/>
  <arg name="map" default="map-16A" doc="map name or file"/>
  <arg name="conf" default="conf7.1" doc="planner configuration name or file"/>
  <arg name="seed" default="0"/>
  <arg name="max_run_time" default="0" doc="mission length, s; 0 = the configuration's"/>
  <arg name="navigation" default="navigation" doc="navigation settings preset or YAML file"/>
  <arg name="planning_period" default="10.0"/>
  <arg name="geofence_side_m" default="4.0" doc="side of the square flying area (the 4 m x 4 m arena)"/>
  <arg name="geofence_centre_x" default="0.125" doc="centre of the area in the map frame (the grid's centre)"/>
  <arg name="geofence_centre_y" default="0.125"/>
  <arg name="geofence_max_height_m" default="2.5"/>
  <arg name="emergency_stop_topic" default="/uav4pe/emergency_stop" doc="std_msgs/Empty: first lands, second disarms"/>
  <arg name="preflight" default="true" doc="refuse to start unless the preflight check clears the flight"/>
  <arg name="preflight_min_battery" default="0.6" doc="battery fraction required by the preflight check"/>
  <arg name="connect_timeout_s" default="30.0"/>
  <arg name="planner" default="true" doc="start the mission planner (false: actions come from elsewhere)"/>
  <arg name="end_with_mission" default="true"/>
  <arg name="rviz" default="false" doc="open rviz with the mission view"/>
  <arg name="record" default="false" doc="record a rosbag of the mission (uav4pe topics, tf, the motion capture) into out"/>
  <arg name="out" default="" doc="folder of the run log, result and bag; empty = $ROS_HOME/runs"/>
  <arg name="run_name" default=""/>

  <!-- wall time: ROS time is the drivers' time; nobody publishes /clock -->
  <param name="/use_sim_time" value="false"/>

  <group ns="$(arg uav)">
    <arg name="prefix" value="$(eval (arg('uav').strip('/') + '/') if arg('uav').strip('/') else '')"/>

    <node pkg="uav4pe_hardware" type="mavlink_bridge" name="mavlink" output="screen" required="true">
      <param name="fcu_url" value="$(arg fcu_url)"/>
      <param name="speed" value="1.0"/>
      <param name="publish_clock" value="false"/>
      <param name="body_frame" value="$(arg prefix)base_link"/>
      <param name="connect_timeout_s" value="$(arg connect_timeout_s)"/>
      <param name="forward_mocap" value="true"/>
      <param name="preflight" value="$(arg preflight)"/>
      <param name="preflight_min_battery" value="$(arg preflight_min_battery)"/>
      <param name="geofence_side_m" value="$(arg geofence_side_m)"/>
      <param name="geofence_max_height_m" value="$(arg geofence_max_height_m)"/>
      <param name="geofence_centre_x" value="$(arg geofence_centre_x)"/>
      <param name="geofence_centre_y" value="$(arg geofence_centre_y)"/>
      <remap from="~mocap" to="$(arg mocap_topic)"/>
      <remap from="~emergency_stop" to="$(arg emergency_stop_topic)"/>
    </node>

    <include file="$(find uav4pe_navigation)/launch/mission.launch">
      <arg name="uav" value="$(arg uav)"/>
      <arg name="vehicle" value="mavlink"/>
      <arg name="map" value="$(arg map)"/>
      <arg name="conf" value="$(arg conf)"/>
      <arg name="seed" value="$(arg seed)"/>
      <arg name="max_run_time" value="$(arg max_run_time)"/>
      <arg name="navigation" value="$(arg navigation)"/>
      <arg name="planning_period" value="$(arg planning_period)"/>
      <arg name="planner" value="$(arg planner)"/>
      <arg name="end_with_mission" value="$(arg end_with_mission)"/>
      <arg name="vision" value="$(arg vision)"/>
      <arg name="out" value="$(arg out)"/>
      <arg name="run_name" value="$(arg run_name)"/>
      <arg name="run_type" value="real"/>
      <!-- on the wall clock the UAV does not wait: no tick is held for a decision (one that comes late is applied
           at the next tick), nor for a camera frame -->
      <arg name="planner_wait" value="0.0"/>
      <arg name="first_planner_wait" value="0.0"/>
      <arg name="rviz" value="$(arg rviz)"/>
      <arg name="record" value="$(arg record)"/>
      <arg name="record_extra" value="$(eval '/' + arg('prefix') + 'mavlink/(.*)|' + arg('mocap_topic'))"/>
    </include>

    <include if="$(arg vision)" file="$(find uav4pe_vision)/launch/vision.launch">
      <arg name="image" value="$(arg camera_topic)"/>
      <arg name="transport" value="$(arg camera_transport)"/>
      <arg name="camera_info" value="$(arg camera_info_topic)"/>
      <arg name="camera_frame" value="$(arg prefix)camera_optical"/>
      <arg name="surface" value="$(arg vision_surface)"/>
    </include>
  </group>
</launch>
