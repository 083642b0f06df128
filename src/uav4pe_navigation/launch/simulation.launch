<!-- UAV4PE simulation mode: the mission planner, the navigation and the uavasr-style emulator on sim time.
     roslaunch uav4pe_navigation simulation.launch map:=map-16A conf:=conf7.1 seed:=0
     The emulator owns /clock and runs in lock-step with the navigation, so the mission flies exactly as in the
     headless simulator; it ends by itself (the navigation node is required) after writing its run log and result. -->
<launch>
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

  <node pkg="uav4pe_environments" type="emulator" name="uavasr" output="log" required="true">
    <param name="speed" value="$(arg speed)"/>
    <param name="battery_model" value="$(arg battery_model)"/>
    <param name="lockstep" value="true"/>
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
    <param name="target_detection" value="$(eval 'vision' if arg('vision') else 'position')"/>
    <!-- vision lock-step: each tick waits for the camera frame due then, so sim speed cannot outrun the camera -->
    <param name="vision_rate_hz" value="$(eval float(arg('camera_rate')) if arg('vision') else 0.0)"/>
    <remap from="~command" to="/uav4pe_mission_planner/command"/>
    <remap from="~vehicle_status" to="/uavasr/status"/>
    <remap from="~vehicle_command" to="/uavasr/command"/>
    <remap from="~vision/surface" to="/uav4pe_vision/surface"/>
    <remap from="~vision/markers" to="/uav4pe_vision/markers"/>
  </node>

  <include if="$(arg vision)" file="$(find uav4pe_vision)/launch/simulated_camera.launch">
    <arg name="map" value="$(arg map)"/>
    <arg name="rate" value="$(arg camera_rate)"/>
    <arg name="seed" value="$(arg seed)"/>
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

  <!-- the bag goes into out, or $ROS_HOME/runs when out is empty (the folder is made): the uav4pe topics and tf.
       Not recorded: the rviz view (markers, path; ./uav4pe replay BAG draws it again from the map and state), the
       annotated camera images and the emulator's own topics (its 50 Hz pose and odometry); recording those slowed
       the lock-step mission threefold, without them by 6 to 19 % (vision off) and 14 to 17 % (vision on). -->
  <node if="$(arg record)" pkg="uav4pe_navigation" type="record_mission" name="uav4pe_bag"
        args="--out '$(arg out)' -e '/uav4pe_(.*)|/tf|/tf_static'
              -x '/uav4pe_vision/image(.*)|/uav4pe_navigation/(markers|path)'"/>
</launch>
