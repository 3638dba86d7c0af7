cmake_minimum_required(VERSION 3.10)
project(diffbot_identification)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  diagnostic_msgs
  diffbot_msgs
  diffbot_sim
  geometry_msgs
  nav_msgs
  rosbag
  roscpp
  roslib
  sensor_msgs
  tf2
)
find_package(Eigen3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML_CPP REQUIRED yaml-cpp)

# Exported: the excitation profile (include/diffbot_identification/excitation.h), which the system
# tests of diffbot_bringup check excite.launch's bags against. The fit (src/identification.h) is private.
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_excitation
  CATKIN_DEPENDS
    diagnostic_msgs
    diffbot_msgs
    diffbot_sim
    geometry_msgs
    nav_msgs
    rosbag
    roscpp
    sensor_msgs
)

include_directories(include src ${catkin_INCLUDE_DIRS})
include_directories(SYSTEM ${YAML_CPP_INCLUDE_DIRS})
# Eigen as a system header: GCC's -Wmaybe-uninitialized false positives inside its small dynamic
# products (the identification's least squares) are not ours to fix.
include_directories(SYSTEM ${EIGEN3_INCLUDE_DIRS})

# Excitation (issue 12, diffbot_bringup's launch/excite.launch, docs/IDENTIFY.md).
# The excitation profile (include/diffbot_identification/excitation.h), computed from a robot file
# read by diffbot_sim's loader (diffbot_sim/robot_file.h).
add_library(${PROJECT_NAME}_excitation STATIC src/excitation.cpp)
target_link_libraries(${PROJECT_NAME}_excitation ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_excitation ${catkin_EXPORTED_TARGETS})
# The driver node: the profile in lockstep with the simulator, or paced on a real robot in a box;
# it records the run (rosbag).
add_executable(excite_driver src/excite_driver.cpp src/excite_driver_node.cpp)
target_link_libraries(excite_driver ${PROJECT_NAME}_excitation ${catkin_LIBRARIES})
add_dependencies(excite_driver ${catkin_EXPORTED_TARGETS})

# ROS-free fit of the model's parameter groups (src/identification.h) on diffbot_sim_core: the
# residual model and replay, Levenberg-Marquardt with covariance, the equation-error start, the
# checks of a run, and the pipeline identify() with splitIntoKeys() and validate().
add_library(${PROJECT_NAME}_fit STATIC
  src/identification.cpp
  src/levenberg_marquardt.cpp
  src/residuals.cpp
  src/run_checks.cpp
  src/start_estimate.cpp
)
target_link_libraries(${PROJECT_NAME}_fit ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_fit ${catkin_EXPORTED_TARGETS})

# Identification tools (docs/IDENTIFY.md): a run's bag and robot files (rosbag, yaml-cpp), then
# `identify` (fit the parameter groups, write a robot file) and `validate` (replay, prediction error).
add_library(${PROJECT_NAME}_identify STATIC src/identify/run_bag.cpp src/identify/write_robot_file.cpp)
target_link_libraries(${PROJECT_NAME}_identify ${PROJECT_NAME}_fit ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES})
add_dependencies(${PROJECT_NAME}_identify ${catkin_EXPORTED_TARGETS})
add_executable(${PROJECT_NAME}_identify_tool src/identify/identify.cpp)
set_target_properties(${PROJECT_NAME}_identify_tool PROPERTIES OUTPUT_NAME identify)
target_link_libraries(${PROJECT_NAME}_identify_tool ${PROJECT_NAME}_identify ${catkin_LIBRARIES})
add_executable(${PROJECT_NAME}_validate_tool src/identify/validate.cpp)
set_target_properties(${PROJECT_NAME}_validate_tool PROPERTIES OUTPUT_NAME validate)
target_link_libraries(${PROJECT_NAME}_validate_tool ${PROJECT_NAME}_identify ${catkin_LIBRARIES})
catkin_install_python(PROGRAMS scripts/plot_validation.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(TARGETS ${PROJECT_NAME}_excitation ${PROJECT_NAME}_identify_tool ${PROJECT_NAME}_validate_tool excite_driver
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/
  DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION}
)

if(CATKIN_ENABLE_TESTING)
  # diffbot_testing: the test robot's defaults (default_params.h).
  find_package(diffbot_testing REQUIRED)
  find_package(diffbot_description REQUIRED)
  include_directories(${diffbot_testing_INCLUDE_DIRS})

  # ROS-free: the robot files, the profile's signs, saturation (diffbot_sim_core run over it), box.
  catkin_add_gtest(excitation_test test/test_excitation.cpp)
  if(TARGET excitation_test)
    target_link_libraries(excitation_test ${PROJECT_NAME}_excitation ${catkin_LIBRARIES})
    target_compile_definitions(excitation_test PRIVATE DIFFBOT_CONFIG_DIR="${diffbot_description_CONFIG_DIR}")
  endif()
  # Identification of the parameter groups on runs simulated in-process.
  catkin_add_gtest(test_identification test/test_identification.cpp)
  if(TARGET test_identification)
    target_link_libraries(test_identification ${PROJECT_NAME}_fit ${catkin_LIBRARIES} GTest::gtest_main)
  endif()
  # The tools on bags written with rosbag::Bag: a bag without /odom, and identify + validate end to end.
  catkin_add_gtest(test_identify_bag test/test_identify_bag.cpp)
  if(TARGET test_identify_bag)
    target_link_libraries(test_identify_bag ${PROJECT_NAME}_identify ${catkin_LIBRARIES} GTest::gtest_main)
    add_dependencies(test_identify_bag ${PROJECT_NAME}_identify_tool ${PROJECT_NAME}_validate_tool)
    target_compile_definitions(test_identify_bag PRIVATE
      IDENTIFY_EXE="$<TARGET_FILE:${PROJECT_NAME}_identify_tool>"
      VALIDATE_EXE="$<TARGET_FILE:${PROJECT_NAME}_validate_tool>")
  endif()
endif()
