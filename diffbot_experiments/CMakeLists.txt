cmake_minimum_required(VERSION 3.10)
project(diffbot_experiments)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  actionlib
  actionlib_msgs
  diagnostic_msgs
  diffbot_control
  diffbot_msgs
  diffbot_sim
  geometry_msgs
  nav_msgs
  roscpp
  roslib
  sensor_msgs
  tf2
  tf2_geometry_msgs
  visualization_msgs
)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML_CPP REQUIRED yaml-cpp)
find_package(Threads REQUIRED)

# Exported: the scenario files and summary (include/diffbot_experiments/scenario.h) and the batch
# engine (batch_engine.h), which the system tests of diffbot_bringup compare the nodes' runs with.
# The recorder, the sequencer and the sweep (src/) are this package's own.
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_scenario ${PROJECT_NAME}_batch
  CATKIN_DEPENDS
    actionlib
    actionlib_msgs
    diagnostic_msgs
    diffbot_control
    diffbot_msgs
    diffbot_sim
    geometry_msgs
    nav_msgs
    roscpp
    sensor_msgs
    tf2
    tf2_geometry_msgs
    visualization_msgs
)

include_directories(include src ${catkin_INCLUDE_DIRS})
include_directories(SYSTEM ${YAML_CPP_INCLUDE_DIRS})

# ROS-free part of the scenario runner: scenario YAML, goal and summary CSV files, summary metrics
# (eq 2-3 and angle wrapping from the header-only diffbot_msgs/planar.h), the stamp-aligned row
# recorder and the goal sequencing.
add_library(${PROJECT_NAME}_scenario STATIC src/scenario.cpp src/scenario_recorder.cpp src/scenario_sequencer.cpp)
target_link_libraries(${PROJECT_NAME}_scenario ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES})
add_dependencies(${PROJECT_NAME}_scenario ${catkin_EXPORTED_TARGETS})

# The batch engine (include/diffbot_experiments/batch_engine.h): the simulator core and the controller
# core in lockstep in one process, as the nodes run them, one summary row per run, threads over runs.
# No ROS communication: only ros::Time's and tf2's arithmetic (the nodes' stamps and yaws, bit for bit).
add_library(${PROJECT_NAME}_batch STATIC src/batch_engine.cpp src/sweep.cpp)
target_link_libraries(${PROJECT_NAME}_batch ${PROJECT_NAME}_scenario ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES}
  Threads::Threads)
add_dependencies(${PROJECT_NAME}_batch ${catkin_EXPORTED_TARGETS})

# rosrun diffbot_experiments sweep: starts on a grid (config/sweeps/*.yaml) or a scenario's goals, by the
# batch engine; the maps by scripts/plot_sweep.py.
add_executable(sweep src/sweep_main.cpp)
target_link_libraries(sweep ${PROJECT_NAME}_batch ${catkin_LIBRARIES})
add_dependencies(sweep ${catkin_EXPORTED_TARGETS})

# The gain search of tune (src/tune.h): ROS-free, evaluated by the batch engine; and its CLI
# (rosrun diffbot_experiments tune), which writes tuned.yaml, table.md and the maps (plot_sweep.py).
add_library(${PROJECT_NAME}_tune STATIC src/tune.cpp)
target_link_libraries(${PROJECT_NAME}_tune ${PROJECT_NAME}_batch)
add_executable(tune src/tune_main.cpp)
target_link_libraries(tune ${PROJECT_NAME}_tune ${catkin_LIBRARIES})
add_dependencies(tune ${catkin_EXPORTED_TARGETS})

# The scenario runner node of the four-point experiment (diffbot_bringup's launch/four_points.launch).
add_executable(scenario_runner src/scenario_runner.cpp src/scenario_runner_node.cpp)
target_link_libraries(scenario_runner ${PROJECT_NAME}_scenario ${catkin_LIBRARIES})
add_dependencies(scenario_runner ${catkin_EXPORTED_TARGETS})

# Fig. 6-8 from a results directory; the maps of a sweep.
catkin_install_python(PROGRAMS scripts/plot_results.py scripts/plot_sweep.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS ${PROJECT_NAME}_batch ${PROJECT_NAME}_scenario scenario_runner sweep tune
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/
  DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION}
)
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(diffbot_testing REQUIRED)
  find_package(diffbot_description REQUIRED)
  include_directories(${diffbot_testing_INCLUDE_DIRS})

  # ROS-free: scenario parsing, CSV files, summary metrics; also checks config/four_points.yaml.
  catkin_add_gtest(scenario_core_test test/test_scenario_core.cpp)
  target_link_libraries(scenario_core_test ${PROJECT_NAME}_scenario)
  target_compile_definitions(scenario_core_test PRIVATE DIFFBOT_EXPERIMENTS_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  # ROS-free: the row recorder (stamp alignment) and the goal sequencing of the runner.
  catkin_add_gtest(scenario_recorder_test test/test_scenario_recorder.cpp)
  target_link_libraries(scenario_recorder_test ${PROJECT_NAME}_scenario)
  catkin_add_gtest(scenario_sequencer_test test/test_scenario_sequencer.cpp)
  target_link_libraries(scenario_sequencer_test ${PROJECT_NAME}_scenario)

  # The batch engine: 1 and 2 threads byte-identical, a start on the goal, a start out of reach
  # within the time limit, the four paper points (A reverses first).
  # The controller's YAML from its source (devel space) or its installed share folder.
  if(diffbot_control_SOURCE_PREFIX)
    set(batch_controller_yaml "${diffbot_control_SOURCE_PREFIX}/config/posture_controller.yaml")
  else()
    set(batch_controller_yaml "${diffbot_control_PREFIX}/share/diffbot_control/config/posture_controller.yaml")
  endif()
  set(robot_yaml "${diffbot_description_CONFIG_DIR}/diffbot.yaml")
  catkin_add_gtest(batch_engine_test test/test_batch_engine.cpp)
  target_link_libraries(batch_engine_test ${PROJECT_NAME}_batch)
  target_compile_definitions(batch_engine_test PRIVATE DIFFBOT_ROBOT_YAML_PATH="${robot_yaml}"
    DIFFBOT_CONTROLLER_YAML_PATH="${batch_controller_yaml}")

  # The sweep: the grid file, its runs, the paper points on the shipped grid, the tool end to end.
  # Also its shards: sweep --shard K/N through GNU parallel (`parallel` on PATH, or the test fails), sweep merge.
  catkin_add_gtest(sweep_test test/test_sweep.cpp)
  target_link_libraries(sweep_test ${PROJECT_NAME}_batch)
  add_dependencies(sweep_test sweep)
  target_compile_definitions(sweep_test PRIVATE DIFFBOT_ROBOT_YAML_PATH="${robot_yaml}"
    DIFFBOT_CONTROLLER_YAML_PATH="${batch_controller_yaml}"
    DIFFBOT_FOUR_POINTS_YAML_PATH="${PROJECT_SOURCE_DIR}/config/four_points.yaml"
    DIFFBOT_DEFAULT_GRID_PATH="${PROJECT_SOURCE_DIR}/config/sweeps/default.yaml"
    DIFFBOT_COM_AHEAD_YAML_PATH="${diffbot_description_CONFIG_DIR}/robots/com_ahead.yaml"
    SWEEP_EXE="$<TARGET_FILE:sweep>")

  # tune: the search on a synthetic problem (objectives, constraints, determinism, budget), the
  # tuned.yaml and table texts, the search on the engine on 1 and 2 threads, the shipped tuned
  # heavy.yaml against the shipped gains, and the tool end to end.
  catkin_add_gtest(tune_test test/test_tune.cpp)
  target_link_libraries(tune_test ${PROJECT_NAME}_tune)
  add_dependencies(tune_test tune)
  target_compile_definitions(tune_test PRIVATE DIFFBOT_ROBOT_YAML_PATH="${robot_yaml}"
    DIFFBOT_CONTROLLER_YAML_PATH="${batch_controller_yaml}"
    DIFFBOT_HEAVY_YAML_PATH="${diffbot_description_CONFIG_DIR}/robots/heavy.yaml"
    DIFFBOT_TUNED_HEAVY_YAML_PATH="${PROJECT_SOURCE_DIR}/config/tuned/heavy.yaml"
    DIFFBOT_DEFAULT_GRID_PATH="${PROJECT_SOURCE_DIR}/config/sweeps/default.yaml"
    TUNE_EXE="$<TARGET_FILE:tune>")

  # plot_results.py on a generated fixture (python unittest, JUnit XML via rosunit.unitrun)
  catkin_run_tests_target(python plot_results python-plot_results.xml
    COMMAND "${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test/plot_results_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/python-plot_results.xml")
endif()
