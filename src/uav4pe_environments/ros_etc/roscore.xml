<!-- The ROS core of a UAV4PE workspace: /etc/ros/roscore.xml with rosout replaced by the rospy rosout of
     uav4pe_environments, which listens on loopback (ROS_IP) like every other UAV4PE node; the C++ rosout of
     ros_comm 1.15 listens on all interfaces. The package's environment hook sets ROS_ETC_DIR to this folder. -->
<launch>
  <group ns="/">
    <param name="rosversion" command="rosversion roslaunch"/>
    <param name="rosdistro" command="rosversion -d"/>
    <node pkg="uav4pe_environments" type="rosout" name="rosout" respawn="true"/>
  </group>
</launch>
