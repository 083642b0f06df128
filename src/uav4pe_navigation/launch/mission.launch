<!-- The mission, the same in every mode: the navigation, the mission planner, the camera mount (tf), and the optional
     rviz view and rosbag. Included by simulation.launch, emulation.launch and real.launch inside their `uav`
     namespace, after they have started the vehicle's owner (the emulator or the MAVLink bridge, whose node name is
     the `vehicle` argument). All names are relative, so two missions in two namespaces do not collide; the body and
     camera frames carry the namespace as a prefix (uav1/base_link) under the one shared `map`.
     Set once here, in the mission's namespace, for the navigation and the planner: planning_period_s and
     first_decision_s. The planner learns the navigation tick and the mission clock's origin from each MissionState.
     The navigation settings go on the parameter server (<rosparam>, uav4pe_navigation/settings), so that
     `rosparam dump` and a bag's parameters record the settings in effect. -->
<launch>
  <arg name="uav" default="" doc="the mission's namespace (empty: none); also the prefix of its tf frames"/>
  <arg name="vehicle" doc="node name of the vehicle's owner in this namespace: uavasr (emulator) or mavlink (bridge)"/>
  <arg name="map" default="map-16A" doc="map name (map-16A, map-16AD, map-16B, map-16BD) or map file"/>
  <arg name="conf" default="conf7.1" doc="planner configuration name or file"/>
  <arg name="seed" default="0" doc="seed of the planner (non-negative integer)"/>
  <arg name="max_run_time" default="0" doc="mission length in seconds of mission time; 0 = the configuration's"/>
  <arg name="navigation" default="navigation" doc="navigation settings preset (navigation, navigation_as_run) or YAML file"/>
  <arg name="planning_period" default="10.0" doc="seconds of mission time between planner decisions"/>
  <arg name="first_decision" default="0.0" doc="mission time of the first planner decision"/>
  <arg name="planner" default="true" doc="start the mission planner (false: actions come from elsewhere)"/>
  <arg name="end_with_mission" default="true" doc="end the launch when the mission ends (navigation required)"/>
  <arg name="vision" default="true" doc="the camera finds the target (target_detection vision); false: reaching the target cell finds it"/>
  <arg name="vision_rate" default="0" doc="camera frames per second of mission time the navigation waits for (lock-step); 0: none"/>
  <arg name="planner_wait" default="5.0" doc="wall seconds a tick at a due time waits for the planner's decision (0: never)"/>
  <arg name="first_planner_wait" default="60.0" doc="the same for the first decision (the planner may still be starting)"/>
  <arg name="out" default="" doc="folder of the run log, result and bag; empty = $ROS_HOME/runs"/>
  <arg name="run_name" default="" doc="file name stem of the run's files; empty = CONF_MAP_seedSEED"/>
  <arg name="run_type" default="simulation" doc="the result's type: simulation, emulation or real"/>
  <arg name="rviz" default="false" doc="open rviz with the mission view"/>
  <arg name="record" default="false" doc="record a rosbag of the mission (uav4pe topics, tf, diagnostics) into out; replay it with ./uav4pe replay BAG"/>
  <arg name="record_extra" default="" doc="more topics (a regular expression of absolute names) for the bag"/>

  <arg name="prefix" value="$(eval (arg('uav').strip('/') + '/') if arg('uav').strip('/') else '')"/>
  <arg name="bag_topics" value="$(eval '/' + arg('prefix') + '(uav4pe_(.*)|camera/camera_info)|/tf|/tf_static|/diagnostics' + (('|' + arg('record_extra')) if arg('record_extra') else ''))"/>
  <arg name="bag_excluded" value="$(eval '/' + arg('prefix') + '(uav4pe_vision/image(.*)|uav4pe_navigation/(markers|path))')"/>
  <arg name="navigation_file" value="$(eval arg('navigation') if arg('navigation').endswith(('.yaml', '.yml')) else find('uav4pe_navigation') + '/config/' + arg('navigation') + '.yaml')"/>

  <param name="planning_period_s" value="$(arg planning_period)"/>
  <param name="first_decision_s" value="$(arg first_decision)"/>

  <node pkg="uav4pe_hardware" type="camera_mount" name="camera_mount" output="log" required="true">
    <param name="body_frame" value="$(arg prefix)base_link"/>
    <param name="camera_frame" value="$(arg prefix)camera_optical"/>
  </node>

  <node pkg="uav4pe_navigation" type="navigation" name="uav4pe_navigation" output="screen"
        required="$(arg end_with_mission)">
    <rosparam command="load" file="$(arg navigation_file)" ns="settings"/>
    <param name="navigation" value="$(arg navigation)"/>
    <param name="end_launch" value="$(arg end_with_mission)"/>
    <param if="$(arg record)" name="wait_for_recorder" value="uav4pe_bag"/>
    <param name="map" value="$(arg map)"/>
    <param name="conf" value="$(arg conf)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="max_run_time" value="$(arg max_run_time)"/>
    <param name="out" value="$(arg out)"/>
    <param name="run_name" value="$(arg run_name)"/>
    <param name="run_type" value="$(arg run_type)"/>
    <param name="target_detection" value="$(eval 'vision' if arg('vision') else 'position')"/>
    <param name="vision_rate_hz" value="$(eval float(arg('vision_rate')) if arg('vision') else 0.0)"/>
    <param name="planner_wait_s" value="$(arg planner_wait)"/>
    <param name="first_planner_wait_s" value="$(arg first_planner_wait)"/>
    <remap from="~command" to="uav4pe_mission_planner/command"/>
    <remap from="~vehicle_status" to="$(arg vehicle)/status"/>
    <remap from="~vehicle_command" to="$(arg vehicle)/command"/>
    <remap from="~battery" to="$(arg vehicle)/battery"/>
    <remap from="~vision/surface" to="uav4pe_vision/surface"/>
    <remap from="~vision/markers" to="uav4pe_vision/markers"/>
  </node>

  <!-- Never required: if the planner dies the navigation and the vehicle side keep running; the navigation's
       watchdog hovers, lands on the nearest safe cell and ends the mission (endReason planner_lost). -->
  <node if="$(arg planner)" pkg="uav4pe_mission_planner" type="mission_planner" name="uav4pe_mission_planner"
        output="log" required="false">
    <param name="conf" value="$(arg conf)"/>
    <param name="seed" value="$(arg seed)"/>
    <remap from="~state" to="uav4pe_navigation/state"/>
  </node>

  <!-- rviz on the shipped view fitted to this map (grid at its start cell, zoom to its size, legend, camera) -->
  <node if="$(arg rviz)" pkg="uav4pe_environments" type="rviz_view" name="rviz" args="--map $(arg map)"/>

  <!-- the bag goes into out, or $ROS_HOME/runs when out is empty (the folder is made): the mission's uav4pe topics,
       tf and diagnostics, and what the mode adds (record_extra: the bridge's topics, the motion capture). Not
       recorded: the rviz view (markers, path; ./uav4pe replay BAG draws it again from the map and state), the
       annotated camera images and the emulator's own topics (its 50 Hz pose and odometry); recording those slowed
       the lock-step mission threefold, without them by 6 to 19 % (vision off) and 14 to 17 % (vision on). -->
  <node if="$(arg record)" pkg="uav4pe_navigation" type="record_mission" name="uav4pe_bag"
        args="--out '$(arg out)' -e '$(arg bag_topics)' -x '$(arg bag_excluded)'"/>
</launch>
