<!-- UAV4PE simulation mode: the mission (mission.launch: planner, navigation, camera mount) with the uavasr-style
     emulator and, by default, the emulated camera and the vision node, on sim time.
     roslaunch uav4pe_navigation simulation.launch map:=map-16A conf:=conf7.1 seed:=0 [uav:=uav1]
     The emulator owns /clock and the UAV's tf frame, and runs in lock-step with the navigation, so the mission flies
     exactly as in the headless simulator; it ends by itself (the navigation node is required) after writing its run
     log and result. One simulation per master: its /clock is the master's sim time (use uav:= for its names). -->
<launch>
  <arg name="uav" default="/" doc="namespace of the mission's nodes, topics and tf frames (/: none)"/>
  <arg name="map" default="map-16A" doc="map name (map-16A, map-16AD, map-16B, map-16BD) or map file"/>
  <arg name="conf" default="conf7.1" doc="planner configuration name or file"/>
  <arg name="seed" default="0" doc="seed of the planner (non-negative integer)"/>
  <arg name="speed" default="0" doc="simulated seconds per wall second; 0 = as fast as possible"/>
  <arg name="max_run_time" default="0" doc="mission length in seconds of sim time; 0 = the configuration's"/>
  <arg name="navigation" default="navigation" doc="navigation settings preset (navigation, navigation_as_run) or YAML file"/>
  <arg name="planning_period" default="10.0" doc="seconds of sim time between planner decisions"/>
  <arg name="rviz" default="false" doc="open rviz with the mission view"/>
  <arg name="record" default="false" doc="record a rosbag of the mission (uav4pe topics, tf) into out; replay it with ./uav4pe replay BAG"/>
  <arg name="out" default="" doc="folder of the run log, result and bag; empty = $ROS_HOME/runs"/>
  <arg name="run_name" default="" doc="file name stem of the run's files; empty = CONF_MAP_seedSEED"/>
  <arg name="battery_model" default="draining" doc="emulator battery: draining (600 s endurance) or constant"/>
  <arg name="planner" default="true" doc="start the mission planner (false: actions come from elsewhere)"/>
  <arg name="end_with_mission" default="true" doc="end the launch when the mission ends (navigation required)"/>
  <arg name="vision" default="true" doc="run the emulated camera and the vision node, and let the camera find the target (target_detection vision); false: reaching the target cell finds it"/>
  <arg name="camera_rate" default="2.5" doc="camera frames per second of sim time (every other navigation tick; uav4pe_vision.in_the_loop.DEFAULT_RATE_HZ, as the headless simulator)"/>

  <param name="/use_sim_time" value="true"/>

  <group ns="$(arg uav)">
    <arg name="prefix" value="$(eval (arg('uav').strip('/') + '/') if arg('uav').strip('/') else '')"/>

    <node pkg="uav4pe_environments" type="emulator" name="uavasr" output="log" required="true">
      <param name="speed" value="$(arg speed)"/>
      <param name="battery_model" value="$(arg battery_model)"/>
      <param name="lockstep" value="true"/>
      <param name="body_frame" value="$(arg prefix)base_link"/>
    </node>

    <include file="$(find uav4pe_navigation)/launch/mission.launch">
      <arg name="uav" value="$(arg uav)"/>
      <arg name="vehicle" value="uavasr"/>
      <arg name="map" value="$(arg map)"/>
      <arg name="conf" value="$(arg conf)"/>
      <arg name="seed" value="$(arg seed)"/>
      <arg name="max_run_time" value="$(arg max_run_time)"/>
      <arg name="navigation" value="$(arg navigation)"/>
      <arg name="planning_period" value="$(arg planning_period)"/>
      <arg name="planner" value="$(arg planner)"/>
      <arg name="end_with_mission" value="$(arg end_with_mission)"/>
      <arg name="vision" value="$(arg vision)"/>
      <!-- vision lock-step: each tick waits for the camera frame due then, so sim speed cannot outrun the camera -->
      <arg name="vision_rate" value="$(arg camera_rate)"/>
      <arg name="out" value="$(arg out)"/>
      <arg name="run_name" value="$(arg run_name)"/>
      <arg name="run_type" value="simulation"/>
      <arg name="rviz" value="$(arg rviz)"/>
      <arg name="record" value="$(arg record)"/>
    </include>

    <include if="$(arg vision)" file="$(find uav4pe_vision)/launch/simulated_camera.launch">
      <arg name="map" value="$(arg map)"/>
      <arg name="rate" value="$(arg camera_rate)"/>
      <arg name="seed" value="$(arg seed)"/>
      <arg name="vehicle_status" value="uavasr/status"/>
      <arg name="body_frame" value="$(arg prefix)base_link"/>
      <arg name="camera_frame" value="$(arg prefix)camera_optical"/>
    </include>
  </group>
</launch>
