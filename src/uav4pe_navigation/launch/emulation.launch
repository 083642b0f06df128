<!-- UAV4PE emulation mode: the mission planner and the navigation fly a PX4 autopilot over MAVLink 2 (pymavlink,
     no MAVROS): the bundled PX4-behaving emulator (start_emulator:=true, the default) or a real PX4 SITL
     (start_emulator:=false; PX4 SITL's offboard link binds 14580 and sends to 14540, which the default fcu_url
     matches).
       roslaunch uav4pe_navigation emulation.launch map:=map-16A conf:=conf7.1 seed:=0
     The MAVLink bridge node owns /clock (mission time from 0, `speed` times the wall clock) and takes the place of
     the uavasr emulator, so the navigation, its run log and its result are those of simulation mode.
     Everything stays on loopback unless fcu_url / emulator_url name another address. -->
<launch>
  <arg name="fcu_url" default="udp://127.0.0.1:14540@127.0.0.1:14580"
       doc="companion side of the MAVLink link (MAVROS-style udp://BIND@REMOTE, udpin://, tcp://, serial:///dev/X:BAUD)"/>
  <arg name="start_emulator" default="true" doc="start the bundled PX4 emulator (false: fly an external PX4 SITL)"/>
  <arg name="emulator_url" default="udp://127.0.0.1:14580@127.0.0.1:14540"
       doc="the emulator's side of the link (PX4 SITL's ports by default)"/>
  <arg name="map" default="map-16A" doc="map name (map-16A, map-16AD, map-16B, map-16BD) or map file"/>
  <arg name="conf" default="conf7.1" doc="planner configuration name or file"/>
  <arg name="seed" default="0" doc="seed of the planner and of the emulator's noise"/>
  <arg name="speed" default="1" doc="physics and mission-clock speed factor (1 for PX4 SITL)"/>
  <arg name="max_run_time" default="0" doc="mission length in seconds of mission time; 0 = the configuration's"/>
  <arg name="navigation" default="navigation" doc="navigation settings preset or YAML file"/>
  <arg name="planning_period" default="10.0" doc="seconds of mission time between planner decisions"/>
  <arg name="battery_model" default="px4_sitl" doc="emulator battery: px4_sitl (refills on disarm) or persistent"/>
  <arg name="initial_battery" default="1.0" doc="emulator battery at start, 0..1"/>
  <arg name="position_noise" default="0.0" doc="emulator position noise std, m"/>
  <arg name="wind_gust" default="0.0" doc="emulator gust velocity std, m/s"/>
  <arg name="emulator_args" default="" doc="more uav4pe-px4-emulator flags, e.g. '--param COM_OF_LOSS_T=0.5'"/>
  <arg name="geofence_side_m" default="4.0" doc="side of the square flying area around the map (0: no geofence)"/>
  <arg name="geofence_max_height_m" default="2.5"/>
  <arg name="rviz" default="false" doc="open rviz with the mission view"/>
  <arg name="record" default="false" doc="record a rosbag of all uav4pe topics into out"/>
  <arg name="out" default="" doc="folder of the run log, result and bag; empty = $ROS_HOME/runs"/>
  <arg name="run_name" default="" doc="file name stem of the run's files; empty = CONF_MAP_seedSEED"/>
  <arg name="planner" default="true" doc="start the mission planner (false: actions come from elsewhere)"/>
  <arg name="end_with_mission" default="true" doc="end the launch when the mission ends"/>
  <arg name="vision" default="true" doc="run the emulated camera and the vision node; the camera finds the target (target_detection vision)"/>

  <param name="/use_sim_time" value="true"/>

  <node if="$(arg start_emulator)" pkg="uav4pe_hardware" type="px4_emulator" name="px4_emulator"
        output="log" required="true"
        args="--url $(arg emulator_url) --speed $(arg speed) --seed $(arg seed) --battery-model $(arg battery_model)
              --initial-battery $(arg initial_battery) --position-noise $(arg position_noise)
              --wind-gust $(arg wind_gust) $(arg emulator_args)"/>

  <node pkg="uav4pe_hardware" type="mavlink_bridge" name="mavlink" output="screen" required="true">
    <param name="fcu_url" value="$(arg fcu_url)"/>
    <param name="speed" value="$(arg speed)"/>
    <param name="geofence_side_m" value="$(arg geofence_side_m)"/>
    <param name="geofence_max_height_m" value="$(arg geofence_max_height_m)"/>
    <param name="geofence_centre_x" value="0.125"/>   <!-- the 16 x 16 grid spans x, y in [-1.875, 2.125] m -->
    <param name="geofence_centre_y" value="0.125"/>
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
    <param name="run_type" value="emulation"/>
    <param name="target_detection" value="$(eval 'vision' if arg('vision') else 'position')"/>
    <remap from="~command" to="/uav4pe_mission_planner/command"/>
    <remap from="~vehicle_status" to="/mavlink/status"/>
    <remap from="~vehicle_command" to="/mavlink/command"/>
    <remap from="~vision/surface" to="/uav4pe_vision/surface"/>
    <remap from="~vision/markers" to="/uav4pe_vision/markers"/>
  </node>

  <!-- the emulated downward camera over the map, from the bridge's vehicle status, and the vision node -->
  <include if="$(arg vision)" file="$(find uav4pe_vision)/launch/simulated_camera.launch">
    <arg name="map" value="$(arg map)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="vehicle_status" value="/mavlink/status"/>
    <arg name="max_frame_age_s" value="0.5"/>
  </include>

  <!-- Never required: if the planner dies the navigation and the vehicle side keep running; the navigation's
       watchdog hovers, lands on the nearest safe cell and ends the mission (endReason planner_lost). -->
  <node if="$(arg planner)" pkg="uav4pe_mission_planner" type="mission_planner" name="uav4pe_mission_planner"
        output="log" required="false">
    <param name="conf" value="$(arg conf)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="planning_period_s" value="$(arg planning_period)"/>
    <remap from="~state" to="/uav4pe_navigation/state"/>
  </node>

  <!-- rviz on the shipped view fitted to this map (grid at its start cell, zoom to its size, legend, camera) -->
  <node if="$(arg rviz)" pkg="uav4pe_environments" type="rviz_view" name="rviz" args="--map $(arg map)"/>

  <!-- the bag goes into out, or $ROS_HOME/runs when out is empty (the folder is made); the rviz view (markers,
       path) and the annotated images are left out: ./uav4pe replay BAG draws the view again from the map and state -->
  <node if="$(arg record)" pkg="uav4pe_navigation" type="record_mission" name="uav4pe_bag"
        args="--out '$(arg out)' -e '/uav4pe_(.*)|/mavlink/(.*)|/tf|/tf_static'
              -x '/uav4pe_vision/image(.*)|/uav4pe_navigation/(markers|path)'"/>
</launch>
