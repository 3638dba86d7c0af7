cmake_minimum_required(VERSION 3.10)
project(diffbot_sim)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  diagnostic_msgs
  diagnostic_updater
  diffbot_msgs
  geometry_msgs
  nav_msgs
  nodelet
  pluginlib
  roscpp
  rosgraph_msgs
  sensor_msgs
  std_msgs
  std_srvs
  tf2
  tf2_geometry_msgs
  tf2_msgs
  tf2_ros
)
find_package(Eigen3 REQUIRED)
# The robot file read without a parameter server (src/robot_file.cpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML_CPP REQUIRED yaml-cpp)

catkin_package(
  INCLUDE_DIRS include
  # The ROS-free model library, and the robot's keys read from the server or a robot file; the
  # node's libraries are its own.
  LIBRARIES ${PROJECT_NAME}_core ${PROJECT_NAME}_robot_file
  CATKIN_DEPENDS
    diagnostic_msgs
    diagnostic_updater
    diffbot_msgs
    geometry_msgs
    nav_msgs
    nodelet
    pluginlib
    roscpp
    rosgraph_msgs
    sensor_msgs
    std_msgs
    std_srvs
    tf2
    tf2_geometry_msgs
    tf2_msgs
    tf2_ros
  DEPENDS EIGEN3
)

include_directories(include ${catkin_INCLUDE_DIRS})
# Eigen as a system header (its own warnings are not ours to fix).
include_directories(SYSTEM ${EIGEN3_INCLUDE_DIRS})

# ROS-free model library: parameters, eq 1-16, RK4 (diffbot_identification fits it to a robot).
add_library(${PROJECT_NAME}_core
  src/diff_drive_model.cpp
  src/model_params.cpp
  src/simulator.cpp
)
# A shared library's exported functions may be replaced at load time (ELF interposition), so GCC
# calls them through the PLT and never inlines them into each other: the model step's four stages
# would each call the exported body-rate and traction functions. We do not interpose them.
target_compile_options(${PROJECT_NAME}_core PRIVATE -fno-semantic-interposition)

# The robot's keys (include/diffbot_sim/robot_file.h): from the parameter server for the node, from
# a robot file for the excitation, identify, the batch engine and the tests, by the same reader.
add_library(${PROJECT_NAME}_robot_file src/robot_file.cpp)
target_include_directories(${PROJECT_NAME}_robot_file PRIVATE ${YAML_CPP_INCLUDE_DIRS})
target_link_libraries(${PROJECT_NAME}_robot_file ${PROJECT_NAME}_core ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES})
add_dependencies(${PROJECT_NAME}_robot_file ${catkin_EXPORTED_TARGETS})

# The ROS interface (one robot or a fleet) and its nodelet; the node executable links the same library.
add_library(${PROJECT_NAME}_nodelet
  src/sim_node.cpp
  src/sim_nodelet.cpp
  src/sim_robot.cpp
)
target_link_libraries(${PROJECT_NAME}_nodelet ${PROJECT_NAME}_core ${PROJECT_NAME}_robot_file ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_nodelet ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})

add_executable(${PROJECT_NAME}_node src/${PROJECT_NAME}_node.cpp)
target_link_libraries(${PROJECT_NAME}_node ${PROJECT_NAME}_nodelet ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_node ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})

# Measurement tools: roscpp round trip between two processes, the achieved real-time factor, and
# the lockstep contract's messages alone (the bound of the lockstep rows of make bench).
add_executable(ping_pong src/tools/ping_pong.cpp)
target_link_libraries(ping_pong ${catkin_LIBRARIES})
add_executable(rtf_meter src/tools/rtf_meter.cpp)
target_link_libraries(rtf_meter ${catkin_LIBRARIES})
add_dependencies(rtf_meter ${catkin_EXPORTED_TARGETS})
add_executable(lockstep_bound src/tools/lockstep_bound.cpp)
target_link_libraries(lockstep_bound ${catkin_LIBRARIES})
add_dependencies(lockstep_bound ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})

install(TARGETS ${PROJECT_NAME}_core ${PROJECT_NAME}_node ${PROJECT_NAME}_nodelet ${PROJECT_NAME}_robot_file lockstep_bound ping_pong rtf_meter
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/
  DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION}
)
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # Unit tests of the ROS-free model library (gtest; run by run_tests_diffbot_sim_gtest).
  catkin_add_gtest(test_diff_drive_model
    test/test_model_params.cpp
    test/test_diff_drive_model.cpp
    test/test_simulator.cpp
    test/test_main.cpp
  )
  # The reader of the lockstep diagnostic (header-only; messages, no master).
  catkin_add_gtest(test_diagnostic_names test/test_diagnostic_names.cpp test/test_main.cpp)
  # 1e5 simulated seconds of turning (about 30 s of CPU), a binary of its own.
  catkin_add_gtest(test_long_run test/test_long_run.cpp test/test_main.cpp)
  if(TARGET test_long_run)
    target_link_libraries(test_long_run ${PROJECT_NAME}_core)
  endif()
  if(TARGET test_diff_drive_model)
    target_link_libraries(test_diff_drive_model ${PROJECT_NAME}_core)
  endif()

  # diffbot_testing: the test robot's defaults (default_params.h) and the rostests' kit.
  find_package(diffbot_testing REQUIRED)
  include_directories(${diffbot_testing_INCLUDE_DIRS})

  # The simulator's own rostests: diffbot_sim_node with the robot of diffbot_description, in a
  # namespace, at realtime_factor 5 (test/sim_integration.test), and beside a second commander.
  find_package(rostest REQUIRED)
  add_rostest_gtest(sim_integration_test test/sim_integration.test test/test_sim_integration.cpp)
  target_link_libraries(sim_integration_test ${catkin_LIBRARIES})
  add_dependencies(sim_integration_test ${PROJECT_NAME}_node ${catkin_EXPORTED_TARGETS})
  add_rostest(test/sim_conflict.test DEPENDENCIES sim_integration_test)
  # The simulator as a drop-in base: base_footprint, start pose, initialpose; publish_tf false,
  # joint names, covariances.
  add_rostest_gtest(sim_drop_in_test test/sim_drop_in.test test/test_sim_drop_in.cpp)
  target_link_libraries(sim_drop_in_test ${catkin_LIBRARIES})
  add_dependencies(sim_drop_in_test ${PROJECT_NAME}_node ${catkin_EXPORTED_TARGETS})
  add_rostest(test/sim_drop_in_no_tf.test DEPENDENCIES sim_drop_in_test)

  # Micro-benchmarks (Google Benchmark): built with the package, never run by the tests.
  # Meaningful only with an optimised library; the workspace builds Release (tools/setup.sh).
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(bench_diff_drive_model test/bench_diff_drive_model.cpp)
    target_link_libraries(bench_diff_drive_model ${PROJECT_NAME}_core benchmark::benchmark)
    install(TARGETS bench_diff_drive_model RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
    if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
      message(WARNING "${PROJECT_NAME}: CMAKE_BUILD_TYPE is '${CMAKE_BUILD_TYPE}', not Release: "
                      "bench_diff_drive_model will time an unoptimised library")
    endif()
  else()
    message(STATUS "${PROJECT_NAME}: Google Benchmark not found, bench_diff_drive_model not built")
  endif()
endif()
