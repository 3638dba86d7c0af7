cmake_minimum_required(VERSION 3.10)
project(diffbot_msgs)

find_package(catkin REQUIRED COMPONENTS
  actionlib_msgs
  geometry_msgs
  message_generation
  std_msgs
)

add_message_files(FILES
  ControllerState.msg
  WheelVelocities.msg
)
add_service_files(FILES
  SetPose.srv
)
add_action_files(FILES
  GoToPose.action
)
generate_messages(DEPENDENCIES
  actionlib_msgs
  geometry_msgs
  std_msgs
)

catkin_package(CATKIN_DEPENDS
  actionlib_msgs
  geometry_msgs
  message_runtime
  std_msgs
)
