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

# include/diffbot_msgs: header-only helpers on the messages' quantities (planar.h, ROS-free), the
# parameter reader of every node (param_reader.h, roscpp) and YAML files read as rosparam reads
# them (yaml_params.h, yaml-cpp), as sensor_msgs ships image_encodings.h.
catkin_package(
  INCLUDE_DIRS include
  CATKIN_DEPENDS
  actionlib_msgs
  geometry_msgs
  message_runtime
  std_msgs
)

install(DIRECTORY include/${PROJECT_NAME}/
  DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION}
  FILES_MATCHING PATTERN "*.h"
)

if(CATKIN_ENABLE_TESTING)
  # The ROS-free helpers of include/diffbot_msgs/planar.h (no ROS master).
  include_directories(include)
  catkin_add_gtest(test_planar test/test_planar.cpp)
  # ParamReader on the keys of YAML documents, typed as rosparam types them (no ROS master).
  find_package(roscpp REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(YAML_CPP REQUIRED yaml-cpp)
  catkin_add_gtest(test_yaml_params test/test_yaml_params.cpp)
  if(TARGET test_yaml_params)
    target_include_directories(test_yaml_params PRIVATE ${roscpp_INCLUDE_DIRS} ${YAML_CPP_INCLUDE_DIRS})
    target_link_libraries(test_yaml_params ${roscpp_LIBRARIES} ${YAML_CPP_LIBRARIES} GTest::gtest_main)
  endif()
endif()
