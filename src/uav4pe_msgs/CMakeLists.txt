cmake_minimum_required(VERSION 3.0.2)
project(uav4pe_msgs)

find_package(catkin REQUIRED COMPONENTS geometry_msgs message_generation sensor_msgs std_msgs)

add_message_files(
  FILES
  Action.msg
  Map.msg
  MarkerDetection.msg
  MarkerDetectionArray.msg
  MissionState.msg
  SurfaceObservation.msg
  VehicleCommand.msg
  VehicleStatus.msg
)
add_service_files(
  FILES
  SetMode.srv
)

generate_messages(DEPENDENCIES geometry_msgs sensor_msgs std_msgs)

catkin_package(CATKIN_DEPENDS geometry_msgs message_runtime sensor_msgs std_msgs)
