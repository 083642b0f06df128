<!-- UAV4PE real mode: the mission on the reference UAV (uav4pe_hardware) over its serial MAVLink link.
       roslaunch uav4pe_navigation real.launch map:=map-16A conf:=conf7.1 mocap_topic:=/vrpn_client_node/uav/pose
     The MAVLink bridge first runs the preflight check (heartbeat, mode, battery, motion capture at >= 30 Hz, UAV
     in the start cell, estimator) and ends the launch unless the flight is cleared. Then it forwards every
     motion-capture pose to PX4 as VISION_POSITION_ESTIMATE (ENU -> NED), keeps the UAV inside the geofence
     (a breach lands and blocks take-off), and listens to the emergency stop: `rostopic pub -1
     /uav4pe/emergency_stop std_msgs/Empty` lands now; a second message disarms. The navigation lands on a low
     battery and refuses take-off until the battery is charged above its resume level (latched).
     Start the motion-capture bridge (VRPN / Vicon) and the camera driver separately; their topics are arguments.
     The serial device and any network endpoint come only from these arguments. -->
<launch>
  <arg name="fcu_url" default="/dev/ttyAMA0:921600" doc="companion side of the link: serial device:baud (or udp/tcp URL)"/>
  <arg name="mocap_topic" default="/vrpn_client_node/uav/pose" doc="geometry_msgs/PoseStamped of the UAV (ENU, map frame)"/>
  <arg name="camera_topic" default="/oak_d_RGB/image_raw/compressed" doc="camera image topic for the vision node"/>
  <arg name="camera_transport" default="compressed" doc="raw | compressed"/>
  <arg name="camera_info_topic" default="/oak_d_RGB/camera_info"/>
  <arg name="vision" default="true" doc="start the vision node on camera_topic; the camera finds the target (target_detection vision)"/>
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
  <arg name="record" default="false"/>
  <arg name="out" default="" doc="folder of the run log, result and bag; empty = $ROS_HOME/runs"/>
  <arg name="run_name" default=""/>

  <!-- the mission clock (from 0 at start-up, at wall speed) comes from the bridge, as in the other modes -->
  <param name="/use_sim_time" value="true"/>

  <node pkg="uav4pe_hardware" type="mavlink_bridge" name="mavlink" output="screen" required="true">
    <param name="fcu_url" value="$(arg fcu_url)"/>
    <param name="speed" value="1.0"/>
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

  <node pkg="uav4pe_navigation" type="navigation" name="uav4pe_navigation" output="screen"
        required="$(arg end_with_mission)">
    <param name="end_launch" value="$(arg end_with_mission)"/>
    <param if="$(arg record)" name="wait_for_recorder" value="/uav4pe_bag"/>
    <param name="map" value="$(arg map)"/>
    <param name="conf" value="$(arg conf)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="max_run_time" value="$(arg max_run_time)"/>
    <param name="navigation" value="$(arg navigation)"/>
    <param name="planning_period_s" value="$(arg planning_period)"/>
    <param name="out" value="$(arg out)"/>
    <param name="run_name" value="$(arg run_name)"/>
    <param name="run_type" value="real"/>
    <param name="target_detection" value="$(eval 'vision' if arg('vision') else 'position')"/>
    <remap from="~command" to="/uav4pe_mission_planner/command"/>
    <remap from="~vehicle_status" to="/mavlink/status"/>
    <remap from="~vehicle_command" to="/mavlink/command"/>
    <remap from="~vision/surface" to="/uav4pe_vision/surface"/>
    <remap from="~vision/markers" to="/uav4pe_vision/markers"/>
  </node>

  <!-- Never required: if the planner dies the navigation and the vehicle side keep running; the navigation's
       watchdog hovers, lands on the nearest safe cell and ends the mission (endReason planner_lost). -->
  <node if="$(arg planner)" pkg="uav4pe_mission_planner" type="mission_planner" name="uav4pe_mission_planner"
        output="log" required="false">
    <param name="conf" value="$(arg conf)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="planning_period_s" value="$(arg planning_period)"/>
    <remap from="~state" to="/uav4pe_navigation/state"/>
  </node>

  <include if="$(arg vision)" file="$(find uav4pe_vision)/launch/vision.launch">
    <arg name="image" value="$(arg camera_topic)"/>
    <arg name="transport" value="$(arg camera_transport)"/>
    <arg name="camera_info" value="$(arg camera_info_topic)"/>
    <arg name="pose" value="/mavlink/pose"/>
  </include>

  <!-- the bag goes into out, or $ROS_HOME/runs when out is empty (the folder is made); the rviz view (markers,
       path) and the annotated images are left out: ./uav4pe replay BAG draws the view again from the map and state -->
  <node if="$(arg record)" pkg="uav4pe_navigation" type="record_mission" name="uav4pe_bag"
        args="--out '$(arg out)' -e '/uav4pe_(.*)|/mavlink/(.*)|/tf|$(arg mocap_topic)|/tf_static'
              -x '/uav4pe_vision/image(.*)|/uav4pe_navigation/(markers|path)'"/>
</launch>
