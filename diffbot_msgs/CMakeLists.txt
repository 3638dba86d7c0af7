cmake_minimum_required(VERSION 3.10)
project(diffbot_msgs)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS
  actionlib_msgs
  diagnostic_msgs
  geometry_msgs
  message_generation
  roscpp
  rosgraph_msgs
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
# them (yaml_params.h, yaml-cpp), as sensor_msgs ships image_encodings.h; and one library, the
# lockstep host where the simulator and controller nodelets of one manager meet (lockstep_host.h):
# a library so that it is one per process; and the clock of a node that keeps it itself
# (own_clock.h), which the simulator and controller nodes share.
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_lockstep ${PROJECT_NAME}_own_clock
  CATKIN_DEPENDS
  actionlib_msgs
  diagnostic_msgs
  geometry_msgs
  message_runtime
  roscpp
  rosgraph_msgs
  std_msgs
)

include_directories(include ${catkin_INCLUDE_DIRS})
add_library(${PROJECT_NAME}_lockstep src/lockstep_host.cpp)
target_link_libraries(${PROJECT_NAME}_lockstep ${catkin_LIBRARIES})
target_compile_options(${PROJECT_NAME}_lockstep PRIVATE -Wall -Wextra)
add_dependencies(${PROJECT_NAME}_lockstep ${catkin_EXPORTED_TARGETS})
add_library(${PROJECT_NAME}_own_clock src/own_clock.cpp)
target_link_libraries(${PROJECT_NAME}_own_clock ${catkin_LIBRARIES})
target_compile_options(${PROJECT_NAME}_own_clock PRIVATE -Wall -Wextra)
add_dependencies(${PROJECT_NAME}_own_clock ${catkin_EXPORTED_TARGETS})
install(TARGETS ${PROJECT_NAME}_lockstep ${PROJECT_NAME}_own_clock
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
)

install(DIRECTORY include/${PROJECT_NAME}/
  DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION}
  FILES_MATCHING PATTERN "*.h"
)

if(CATKIN_ENABLE_TESTING)
  # The ROS-free helpers of include/diffbot_msgs/planar.h (no ROS master).
  catkin_add_gtest(test_planar test/test_planar.cpp)
  # The lockstep host: which thread serves a guest's callback queue, and when (no ROS master).
  catkin_add_gtest(test_lockstep_host test/test_lockstep_host.cpp)
  if(TARGET test_lockstep_host)
    target_link_libraries(test_lockstep_host ${PROJECT_NAME}_lockstep GTest::gtest_main)
  endif()
  # LatchedPublisher: what a subscriber that connects late gets (rostest: a master, one process).
  find_package(rostest REQUIRED)
  add_rostest_gtest(test_latched_publisher test/latched_publisher.test test/test_latched_publisher.cpp)
  target_link_libraries(test_latched_publisher ${catkin_LIBRARIES})
  add_dependencies(test_latched_publisher ${catkin_EXPORTED_TARGETS})
  # own_clock.h: on simulated time from 0, then at each /clock in the thread that takes it in
  # (rostest: a master and another process's /clock).
  add_rostest_gtest(test_own_clock test/own_clock.test test/test_own_clock.cpp)
  target_link_libraries(test_own_clock ${PROJECT_NAME}_own_clock ${catkin_LIBRARIES})
  add_dependencies(test_own_clock ${catkin_EXPORTED_TARGETS})
  # DiagnosticsListeners: /diagnostics' subscribers counted from connect callbacks (rostest, one process).
  add_rostest_gtest(test_diagnostics_listeners test/diagnostics_listeners.test test/test_diagnostics_listeners.cpp)
  target_link_libraries(test_diagnostics_listeners ${catkin_LIBRARIES})
  add_dependencies(test_diagnostics_listeners ${catkin_EXPORTED_TARGETS})
  # ParamReader on the keys of YAML documents, typed as rosparam types them (no ROS master).
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(YAML_CPP REQUIRED yaml-cpp)
  catkin_add_gtest(test_yaml_params test/test_yaml_params.cpp)
  if(TARGET test_yaml_params)
    target_include_directories(test_yaml_params PRIVATE ${YAML_CPP_INCLUDE_DIRS})
    target_link_libraries(test_yaml_params ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES} GTest::gtest_main)
  endif()
endif()
