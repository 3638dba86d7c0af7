cmake_minimum_required(VERSION 3.10)
project(diffbot_control)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  actionlib
  actionlib_msgs
  diagnostic_msgs
  diagnostic_updater
  diffbot_msgs
  dynamic_reconfigure
  geometry_msgs
  move_base_msgs
  nav_msgs
  nodelet
  pluginlib
  roscpp
  tf2
  tf2_geometry_msgs
  tf2_ros
)

generate_dynamic_reconfigure_options(cfg/PostureController.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core
  CATKIN_DEPENDS
    actionlib
    actionlib_msgs
    diagnostic_msgs
    diagnostic_updater
    diffbot_msgs
    dynamic_reconfigure
    geometry_msgs
    move_base_msgs
    nav_msgs
    nodelet
    pluginlib
    roscpp
    tf2
    tf2_geometry_msgs
    tf2_ros
)

include_directories(include ${catkin_INCLUDE_DIRS})

# ROS-free posture law (eq 17-24), velocity limits, parameter checks and the controller core (goal
# lifecycle, status of each tick, tick grid). From diffbot_msgs it uses
# only the header-only, ROS-free diffbot_msgs/planar.h (poses, eq 2-4, angle wrapping, pose checks).
add_library(${PROJECT_NAME}_core
  src/controller_core.cpp
  src/controller_params.cpp
  src/posture_law.cpp
  src/progress_monitor.cpp
)
add_dependencies(${PROJECT_NAME}_core ${catkin_EXPORTED_TARGETS})

# The ROS node: topics, action, tf2, dynamic_reconfigure around the law.
# It is a library (with the nodelet) that the node executable links.
add_library(${PROJECT_NAME}_nodelet
  src/action_goal.cpp
  src/controller_group.cpp
  src/goal_ends.cpp
  src/posture_controller.cpp
  src/posture_controller_nodelet.cpp
  src/read_controller_params.cpp
)
target_link_libraries(${PROJECT_NAME}_nodelet ${PROJECT_NAME}_core ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_nodelet ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})

add_executable(posture_controller_node src/posture_controller_node.cpp)
target_link_libraries(posture_controller_node ${PROJECT_NAME}_nodelet ${catkin_LIBRARIES})

install(TARGETS ${PROJECT_NAME}_core ${PROJECT_NAME}_nodelet posture_controller_node
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/
  DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION}
)
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # The tests of "the default gains" read them from the file that defines them,
  # config/posture_controller.yaml, and the wheel geometry from the default robot's YAML,
  # diffbot_description/config/diffbot.yaml (test/shipped_config.h, yaml-cpp), a test dependency.
  # In a workspace of diffbot_msgs and diffbot_control alone, the geometry comes from
  # config/turtlebot3_burger.yaml, the same r and L.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(YAML_CPP REQUIRED yaml-cpp)
  set(DIFFBOT_CONTROLLER_YAML "${PROJECT_SOURCE_DIR}/config/posture_controller.yaml")
  # diffbot_description and diffbot_sim are test dependencies: where the workspace holds them they
  # must be found (otherwise a test would quietly use the Burger's file or be left out without a
  # word); in a workspace of this package alone they are not there.
  foreach(test_package diffbot_description diffbot_sim)
    set(search QUIET)
    if(test_package IN_LIST CATKIN_ORDERED_PACKAGES)
      set(search REQUIRED)
    endif()
    find_package(${test_package} ${search})
  endforeach()
  if(diffbot_description_FOUND)
    set(DIFFBOT_SHIPPED_YAML "${diffbot_description_CONFIG_DIR}/diffbot.yaml")
    set(DIFFBOT_DEFAULT_ROBOT_PRESENT 1)
  else()
    set(DIFFBOT_SHIPPED_YAML "${PROJECT_SOURCE_DIR}/config/turtlebot3_burger.yaml")
    set(DIFFBOT_DEFAULT_ROBOT_PRESENT 0)
  endif()

  # Unit tests of the law (no ROS master).
  catkin_add_gtest(test_posture_law test/test_posture_law.cpp)
  target_link_libraries(test_posture_law ${PROJECT_NAME}_core ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES})
  target_include_directories(test_posture_law SYSTEM PRIVATE ${YAML_CPP_INCLUDE_DIRS})
  target_compile_definitions(test_posture_law PRIVATE DIFFBOT_YAML_PATH="${DIFFBOT_SHIPPED_YAML}"
    DIFFBOT_CONTROLLER_YAML_PATH="${DIFFBOT_CONTROLLER_YAML}")

  # The controller core: goal lifecycle, status of each tick, stale odometry, lockstep grid (no ROS).
  catkin_add_gtest(test_controller_core test/test_controller_core.cpp)
  target_link_libraries(test_controller_core ${PROJECT_NAME}_core)

  # The patience: progress judged by the law's Lyapunov function (no ROS).
  catkin_add_gtest(test_progress_monitor test/test_progress_monitor.cpp)
  target_link_libraries(test_progress_monitor ${PROJECT_NAME}_core)

  # The defaults in code (PostureGains, ControllerParams, the .cfg) against the YAML files.
  catkin_add_gtest(test_defaults test/test_defaults.cpp)
  target_link_libraries(test_defaults ${PROJECT_NAME}_core ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES})
  target_include_directories(test_defaults SYSTEM PRIVATE ${YAML_CPP_INCLUDE_DIRS})
  target_compile_definitions(test_defaults PRIVATE DIFFBOT_YAML_PATH="${DIFFBOT_SHIPPED_YAML}"
    DIFFBOT_CONTROLLER_YAML_PATH="${DIFFBOT_CONTROLLER_YAML}"
    DIFFBOT_DEFAULT_ROBOT_PRESENT=${DIFFBOT_DEFAULT_ROBOT_PRESENT})
  add_dependencies(test_defaults ${PROJECT_NAME}_gencfg)

  # The law at control_rate on the dynamic model of diffbot_sim (eq 1-16), without ROS: only where
  # diffbot_sim is in the workspace (a test dependency; the controller itself does not need it).
  if(diffbot_sim_FOUND)
    catkin_add_gtest(test_closed_loop_model test/test_closed_loop_model.cpp)
    target_link_libraries(test_closed_loop_model ${PROJECT_NAME}_core ${diffbot_sim_LIBRARIES} ${catkin_LIBRARIES}
      ${YAML_CPP_LIBRARIES})
    target_include_directories(test_closed_loop_model SYSTEM PRIVATE ${YAML_CPP_INCLUDE_DIRS} ${diffbot_sim_INCLUDE_DIRS})
    target_compile_definitions(test_closed_loop_model PRIVATE DIFFBOT_YAML_PATH="${DIFFBOT_SHIPPED_YAML}"
      DIFFBOT_CONTROLLER_YAML_PATH="${DIFFBOT_CONTROLLER_YAML}")
  else()
    message(STATUS "diffbot_sim not in the workspace: test_closed_loop_model is not built")
  endif()

  # The rostests below share diffbot_testing, the header-only test kit (waits, goals, the fake world,
  # the rostest main).
  find_package(rostest REQUIRED)
  find_package(diffbot_testing REQUIRED)
  include_directories(${diffbot_testing_INCLUDE_DIRS})

  # The node alone against a fake clock and odometry published by the test.
  add_rostest_gtest(test_posture_controller_node test/posture_controller_node.test
    test/test_posture_controller_node.cpp
  )
  target_link_libraries(test_posture_controller_node ${PROJECT_NAME}_core ${catkin_LIBRARIES})
  add_dependencies(test_posture_controller_node posture_controller_node ${catkin_EXPORTED_TARGETS})

  # A goal never waits for a robot that is not there, nor runs for ever (odom_timeout, patience).
  add_rostest_gtest(test_goal_safety test/goal_safety.test test/test_goal_safety.cpp)
  target_link_libraries(test_goal_safety ${catkin_LIBRARIES})
  add_dependencies(test_goal_safety posture_controller_node ${catkin_EXPORTED_TARGETS})

  # On sim time with no /clock at all: one warning naming /use_sim_time and the likely cause.
  add_rostest_gtest(test_startup_no_clock test/startup_no_clock.test test/test_startup_no_clock.cpp)
  target_link_libraries(test_startup_no_clock ${catkin_LIBRARIES})
  add_dependencies(test_startup_no_clock posture_controller_node ${catkin_EXPORTED_TARGETS})

  # The node in lockstep against a fake lockstep simulator whose clock jumps back by 100 s.
  add_rostest_gtest(test_posture_controller_lockstep test/posture_controller_lockstep.test
    test/test_posture_controller_lockstep.cpp
  )
  target_link_libraries(test_posture_controller_lockstep ${catkin_LIBRARIES})
  add_dependencies(test_posture_controller_lockstep posture_controller_node ${catkin_EXPORTED_TARGETS})

  # Lockstep with /clock lagging behind /odom (a lossy link): fresh odometry is not stale.
  add_rostest_gtest(test_lockstep_clock_lag test/lockstep_clock_lag.test test/test_lockstep_clock_lag.cpp)
  target_link_libraries(test_lockstep_clock_lag ${catkin_LIBRARIES})
  add_dependencies(test_lockstep_clock_lag posture_controller_node ${catkin_EXPORTED_TARGETS})

  # Lockstep with ~clock_from_odom: the time from the odometry's stamps, no /clock subscription.
  add_rostest_gtest(test_clock_from_odom test/clock_from_odom.test test/test_clock_from_odom.cpp)
  target_link_libraries(test_clock_from_odom ${catkin_LIBRARIES})
  add_dependencies(test_clock_from_odom posture_controller_node ${catkin_EXPORTED_TARGETS})

  # controller.launch alone (cmd_vel, wall time) driving a kinematic fake base that the test plays.
  add_rostest_gtest(test_controller_standalone test/controller_standalone.test test/test_controller_standalone.cpp)
  target_link_libraries(test_controller_standalone ${catkin_LIBRARIES})
  add_dependencies(test_controller_standalone posture_controller_node ${catkin_EXPORTED_TARGETS})
endif()
