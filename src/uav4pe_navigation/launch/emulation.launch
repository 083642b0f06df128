<!-- UAV4PE emulation mode: the mission (mission.launch) flies a PX4 autopilot over MAVLink 2 (pymavlink, no MAVROS):
     the bundled PX4-behaving emulator (start_emulator:=true, the default) or a real PX4 SITL (start_emulator:=false).
       roslaunch uav4pe_navigation emulation.launch map:=map-16A conf:=conf7.1 seed:=0 [uav:=uav1]
     The link: with no fcu_url and no emulator_url, the bridge and the bundled emulator meet on a free loopback UDP
     port picked at launch (uav4pe_hardware.link_params), so nothing collides with another user's PX4 SITL or a
     second mission. A PX4 SITL you start yourself uses its documented offboard ports: start_emulator:=false takes
     fcu_url udp://127.0.0.1:14540@127.0.0.1:14580 (binds 14540, sends to PX4's 14580) unless you give another.
     The MAVLink bridge takes the place of the uavasr emulator: it owns the UAV's tf frame and, with clock:=true (the
     default), /clock (mission time from 0, `speed` times the wall clock), so the navigation, its run log and its
     result are those of simulation mode. Two emulation missions on one master: uav:=uav1 and uav:=uav2, and
     clock:=false for all but one (they then share its clock). Everything stays on loopback unless a URL names
     another address. -->
<launch>
  <arg name="uav" default="/" doc="namespace of the mission's nodes, topics and tf frames (/: none)"/>
  <arg name="fcu_url" default="" doc="companion side of the MAVLink link (udp://BIND@REMOTE, udpin://, tcp://, serial:///dev/X:BAUD); empty: a free port with the bundled emulator, PX4 SITL's 14540 without it"/>
  <arg name="start_emulator" default="true" doc="start the bundled PX4 emulator (false: fly an external PX4 SITL)"/>
  <arg name="emulator_url" default="" doc="the emulator's side of the link; empty: the free port's other end (or PX4 SITL's ports when fcu_url is given)"/>
  <arg name="clock" default="true" doc="the bridge publishes /clock (false: a second mission on a master whose clock another mission owns)"/>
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
  <arg name="record" default="false" doc="record a rosbag of the mission (uav4pe topics, tf) into out; replay it with ./uav4pe replay BAG"/>
  <arg name="out" default="" doc="folder of the run log, result and bag; empty = $ROS_HOME/runs"/>
  <arg name="run_name" default="" doc="file name stem of the run's files; empty = CONF_MAP_seedSEED"/>
  <arg name="planner" default="true" doc="start the mission planner (false: actions come from elsewhere)"/>
  <arg name="end_with_mission" default="true" doc="end the launch when the mission ends"/>
  <arg name="vision" default="true" doc="run the emulated camera and the vision node; the camera finds the target (target_detection vision)"/>

  <arg name="free_link" value="$(eval bool(arg('start_emulator')) and not arg('fcu_url') and not arg('emulator_url'))"/>
  <arg name="companion_url" value="$(eval 'param:mavlink_link/companion' if arg('free_link') else (arg('fcu_url') or 'udp://127.0.0.1:14540@127.0.0.1:14580'))"/>
  <arg name="autopilot_url" value="$(eval 'param:mavlink_link/autopilot' if arg('free_link') else (arg('emulator_url') or 'udp://127.0.0.1:14580@127.0.0.1:14540'))"/>

  <param name="/use_sim_time" value="true"/>

  <group ns="$(arg uav)">
    <arg name="prefix" value="$(eval (arg('uav').strip('/') + '/') if arg('uav').strip('/') else '')"/>
    <param if="$(arg free_link)" name="mavlink_link" type="yaml" command="rosrun uav4pe_hardware free_mavlink_link"/>

    <node if="$(arg start_emulator)" pkg="uav4pe_hardware" type="px4_emulator" name="px4_emulator"
          output="log" required="true"
          args="--url $(arg autopilot_url) --speed $(arg speed) --seed $(arg seed) --battery-model $(arg battery_model)
                --initial-battery $(arg initial_battery) --position-noise $(arg position_noise)
                --wind-gust $(arg wind_gust) $(arg emulator_args)"/>

    <node pkg="uav4pe_hardware" type="mavlink_bridge" name="mavlink" output="screen" required="true">
      <param name="fcu_url" value="$(arg companion_url)"/>
      <param name="speed" value="$(arg speed)"/>
      <param name="publish_clock" value="$(arg clock)"/>
      <param name="body_frame" value="$(arg prefix)base_link"/>
      <param name="geofence_side_m" value="$(arg geofence_side_m)"/>
      <param name="geofence_max_height_m" value="$(arg geofence_max_height_m)"/>
      <param name="geofence_centre_x" value="0.125"/>   <!-- the 16 x 16 grid spans x, y in [-1.875, 2.125] m -->
      <param name="geofence_centre_y" value="0.125"/>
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
      <arg name="run_type" value="emulation"/>
      <arg name="rviz" value="$(arg rviz)"/>
      <arg name="record" value="$(arg record)"/>
      <arg name="record_extra" value="$(eval '/' + arg('prefix') + 'mavlink/(.*)')"/>
    </include>

    <!-- the emulated downward camera over the map, from the bridge's vehicle status, and the vision node -->
    <include if="$(arg vision)" file="$(find uav4pe_vision)/launch/simulated_camera.launch">
      <arg name="map" value="$(arg map)"/>
      <arg name="seed" value="$(arg seed)"/>
      <arg name="vehicle_status" value="mavlink/status"/>
      <arg name="max_frame_age_s" value="0.5"/>
      <arg name="body_frame" value="$(arg prefix)base_link"/>
      <arg name="camera_frame" value="$(arg prefix)camera_optical"/>
    </include>
  </group>
</launch>
