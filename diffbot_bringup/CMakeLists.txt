cmake_minimum_required(VERSION 3.10)
project(diffbot_bringup)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  actionlib
  actionlib_msgs
  diagnostic_msgs
  diffbot_msgs
  diffbot_sim
  geometry_msgs
  nav_msgs
  rosbag_storage
  roscpp
  roslib
  sensor_msgs
  std_srvs
  tf2
  tf2_geometry_msgs
  tf2_ros
  visualization_msgs
)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML_CPP REQUIRED yaml-cpp)

# Nothing is exported (executables, launch and config only); the runtime dependencies are listed
# so that packages depending on diffbot_bringup get them.
catkin_package(CATKIN_DEPENDS
  actionlib
  actionlib_msgs
  diagnostic_msgs
  diffbot_msgs
  diffbot_sim
  geometry_msgs
  nav_msgs
  rosbag_storage
  roscpp
  roslib
  sensor_msgs
  std_srvs
  tf2
  tf2_geometry_msgs
  tf2_ros
  visualization_msgs
)

include_directories(${catkin_INCLUDE_DIRS} ${YAML_CPP_INCLUDE_DIRS})

# Scenario runner.
include_directories(include)

# ROS-free part of the scenario runner: scenario YAML, goal and summary CSV files, summary metrics
# (eq 2-3 and angle wrapping from the header-only diffbot_msgs/planar.h), the stamp-aligned row
# recorder and the goal sequencing.
add_library(${PROJECT_NAME}_scenario STATIC src/scenario_runner_core.cpp src/scenario_runner_recorder.cpp
  src/scenario_runner_sequencer.cpp)
target_link_libraries(${PROJECT_NAME}_scenario ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES})
add_dependencies(${PROJECT_NAME}_scenario ${catkin_EXPORTED_TARGETS})

# The batch engine (include/diffbot_bringup/batch_engine.h): the simulator core and the controller
# core in lockstep in one process, as the nodes run them, one summary row per run, threads over runs.
# No ROS communication: only ros::Time's and tf2's arithmetic (the nodes' stamps and yaws, bit for bit).
find_package(diffbot_control REQUIRED)
find_package(Threads REQUIRED)
include_directories(${diffbot_control_INCLUDE_DIRS})
add_library(${PROJECT_NAME}_batch STATIC src/batch_engine.cpp src/sweep.cpp)
target_link_libraries(${PROJECT_NAME}_batch ${PROJECT_NAME}_scenario ${diffbot_control_LIBRARIES} ${catkin_LIBRARIES}
  ${YAML_CPP_LIBRARIES} Threads::Threads)
add_dependencies(${PROJECT_NAME}_batch ${catkin_EXPORTED_TARGETS})

# rosrun diffbot_bringup sweep: starts on a grid (config/sweeps/*.yaml) or a scenario's goals, by the
# batch engine; the maps by scripts/plot_sweep.py.
add_executable(sweep src/sweep_main.cpp)
target_link_libraries(sweep ${PROJECT_NAME}_batch ${catkin_LIBRARIES})
add_dependencies(sweep ${catkin_EXPORTED_TARGETS})
install(TARGETS sweep RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# The scenario runner node of the four-point experiment (launch/four_points.launch).
add_executable(scenario_runner src/scenario_runner.cpp src/scenario_runner_node.cpp)
target_link_libraries(scenario_runner ${PROJECT_NAME}_scenario ${catkin_LIBRARIES})
add_dependencies(scenario_runner ${catkin_EXPORTED_TARGETS})

install(TARGETS scenario_runner
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)

# Excitation for the identification (issue 12, launch/excite.launch, docs/IDENTIFY.md).
# ROS-free: the robot file and the excitation profile (include/diffbot_bringup/excitation.h).
add_library(${PROJECT_NAME}_excitation STATIC src/excitation.cpp)
target_link_libraries(${PROJECT_NAME}_excitation ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES})
add_dependencies(${PROJECT_NAME}_excitation ${catkin_EXPORTED_TARGETS})
# The driver node: the profile in lockstep with the simulator, or paced on a real robot in a box;
# it records the run (rosbag_storage).
add_executable(excite_driver src/excite_driver.cpp src/excite_driver_node.cpp)
target_link_libraries(excite_driver ${PROJECT_NAME}_excitation ${catkin_LIBRARIES})
add_dependencies(excite_driver ${catkin_EXPORTED_TARGETS})
install(TARGETS excite_driver
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)

# Visualisation nodes.
# path_publisher: odom -> nav_msgs/Path for rviz (src/path_publisher.h)
add_executable(path_publisher src/path_publisher.cpp src/path_publisher_node.cpp)
add_dependencies(path_publisher ${catkin_EXPORTED_TARGETS})
target_link_libraries(path_publisher ${catkin_LIBRARIES})
install(TARGETS path_publisher RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# Fig. 6-8 from a results directory; rviz recording of a bag on a virtual display
catkin_install_python(PROGRAMS scripts/plot_results.py scripts/plot_sweep.py scripts/fleet_goals.py scripts/diffbot_description.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(PROGRAMS scripts/record_rviz.sh DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY config launch rviz urdf
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}
)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # diffbot_testing: the header-only test kit the rostests share (waits, goals, watches, the fake
  # world, the rostest main); test/: this package's own helpers (scenario CSVs and runs).
  find_package(diffbot_testing REQUIRED)
  include_directories(test ${diffbot_testing_INCLUDE_DIRS})

  # Simulator integration tests.
  add_rostest_gtest(sim_integration_test test/sim_integration.test test/test_sim_integration.cpp)
  target_link_libraries(sim_integration_test ${catkin_LIBRARIES})
  add_dependencies(sim_integration_test ${catkin_EXPORTED_TARGETS})
  add_rostest(test/sim_conflict.test DEPENDENCIES sim_integration_test)
  # The simulator as a drop-in base: base_footprint, start pose, initialpose; publish_tf false,
  # joint names, covariances.
  add_rostest_gtest(sim_drop_in_test test/sim_drop_in.test test/test_sim_drop_in.cpp)
  target_link_libraries(sim_drop_in_test ${catkin_LIBRARIES})
  add_dependencies(sim_drop_in_test ${catkin_EXPORTED_TARGETS})
  add_rostest(test/sim_drop_in_no_tf.test DEPENDENCIES sim_drop_in_test)
  add_rostest_gtest(multi_robot_test test/multi_robot.test test/test_multi_robot.cpp)
  target_link_libraries(multi_robot_test ${catkin_LIBRARIES})
  add_dependencies(multi_robot_test ${catkin_EXPORTED_TARGETS})
  add_rostest_gtest(bad_config_test test/bad_config.test test/test_bad_config.cpp)
  target_link_libraries(bad_config_test ${catkin_LIBRARIES})

  # Controller integration tests.
  add_rostest_gtest(control_integration_test test/control_integration.test test/test_control_integration.cpp)
  target_link_libraries(control_integration_test ${catkin_LIBRARIES})
  add_dependencies(control_integration_test ${catkin_EXPORTED_TARGETS})
  # diffbot.launch as a drop-in base (wheel_cmd output, real time): teleop on cmd_vel with the idle
  # controller quiet and no conflict, topic goals cancelled on go_to_pose/cancel (by id and by an
  # empty GoalID), a move_base client's goal reached, initialpose teleports and refuses a NaN.
  find_package(move_base_msgs REQUIRED)
  add_rostest_gtest(drop_in_base_test test/drop_in_base.test test/test_drop_in_base.cpp)
  target_include_directories(drop_in_base_test PRIVATE ${move_base_msgs_INCLUDE_DIRS})
  target_link_libraries(drop_in_base_test ${catkin_LIBRARIES})
  add_dependencies(drop_in_base_test ${catkin_EXPORTED_TARGETS})
  # diffbot.launch with output:=cmd_vel: the four paper points through the simulator's cmd_vel,
  # nothing on wheel_cmd; and ~output cmd_vel with lockstep refused at start.
  add_rostest_gtest(cmd_vel_output_test test/cmd_vel_output.test test/test_cmd_vel_output.cpp)
  target_link_libraries(cmd_vel_output_test ${catkin_LIBRARIES})
  add_dependencies(cmd_vel_output_test ${catkin_EXPORTED_TARGETS})

  # Scenario tests.
  # ROS-free: scenario parsing, CSV files, summary metrics; also checks config/four_points.yaml.
  catkin_add_gtest(scenario_core_test test/test_scenario_core.cpp)
  target_link_libraries(scenario_core_test ${PROJECT_NAME}_scenario)
  target_compile_definitions(scenario_core_test PRIVATE DIFFBOT_BRINGUP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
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
  catkin_add_gtest(batch_engine_test test/test_batch_engine.cpp)
  target_link_libraries(batch_engine_test ${PROJECT_NAME}_batch)
  target_compile_definitions(batch_engine_test PRIVATE DIFFBOT_ROBOT_YAML_PATH="${PROJECT_SOURCE_DIR}/config/diffbot.yaml"
    DIFFBOT_CONTROLLER_YAML_PATH="${batch_controller_yaml}")

  # The sweep: the grid file, its runs, the paper points on the shipped grid, the tool end to end.
  catkin_add_gtest(sweep_test test/test_sweep.cpp)
  target_link_libraries(sweep_test ${PROJECT_NAME}_batch)
  add_dependencies(sweep_test sweep)
  target_compile_definitions(sweep_test PRIVATE DIFFBOT_ROBOT_YAML_PATH="${PROJECT_SOURCE_DIR}/config/diffbot.yaml"
    DIFFBOT_CONTROLLER_YAML_PATH="${batch_controller_yaml}"
    DIFFBOT_FOUR_POINTS_YAML_PATH="${PROJECT_SOURCE_DIR}/config/four_points.yaml"
    DIFFBOT_DEFAULT_GRID_PATH="${PROJECT_SOURCE_DIR}/config/sweeps/default.yaml"
    SWEEP_EXE="$<TARGET_FILE:sweep>")

  # Bound to the nodes: four_points.launch in lockstep and the batch engine on the same starts
  # (test/batch_engine_points.yaml: the four paper points and three more), the same summary rows to the bit.
  add_rostest_gtest(batch_engine_nodes_test test/batch_engine_nodes.test test/test_batch_engine_nodes.cpp)
  target_link_libraries(batch_engine_nodes_test ${PROJECT_NAME}_batch ${catkin_LIBRARIES})
  add_dependencies(batch_engine_nodes_test scenario_runner ${catkin_EXPORTED_TARGETS})
  # The same from a start off the origin, turned (test/batch_engine_start.yaml).
  add_rostest(test/batch_engine_start.test DEPENDENCIES batch_engine_nodes_test)

  # four_points.launch in a namespace: all four goals reached, CSV headers and columns.
  add_rostest_gtest(scenario_four_points_test test/scenario_four_points.test test/test_scenario_four_points.cpp)
  target_link_libraries(scenario_four_points_test ${PROJECT_NAME}_scenario ${catkin_LIBRARIES})
  add_dependencies(scenario_four_points_test scenario_runner ${catkin_EXPORTED_TARGETS})

  # The runner's exit code when run directly (0 reached, 1 missed, 2 bad scenario).
  add_rostest_gtest(scenario_exit_code_test test/scenario_exit_code.test test/test_scenario_exit_code.cpp)
  target_link_libraries(scenario_exit_code_test ${catkin_LIBRARIES})
  add_dependencies(scenario_exit_code_test scenario_runner ${catkin_EXPORTED_TARGETS})
  target_compile_definitions(scenario_exit_code_test PRIVATE SCENARIO_RUNNER_EXE="$<TARGET_FILE:scenario_runner>")

  # Lockstep repeatability: four_points.launch twice in lockstep at full speed (each with its own
  # master), byte-identical goal_*.csv and summary.csv; bounds the wall time of one run.
  add_rostest_gtest(lockstep_repeat_test test/lockstep_repeat.test test/test_lockstep_repeat.cpp)
  target_link_libraries(lockstep_repeat_test ${catkin_LIBRARIES})
  add_dependencies(lockstep_repeat_test scenario_runner ${catkin_EXPORTED_TARGETS})
  # Lockstep under a stalled controller (SIGSTOP for 3 s in goal A, and during start-up): the
  # CSVs are byte-identical to an undisturbed run's.
  add_rostest_gtest(lockstep_stall_test test/lockstep_stall_goal.test test/test_lockstep_stall.cpp)
  target_link_libraries(lockstep_stall_test ${catkin_LIBRARIES})
  add_dependencies(lockstep_stall_test scenario_runner ${catkin_EXPORTED_TARGETS})
  add_rostest(test/lockstep_stall_startup.test DEPENDENCIES lockstep_stall_test)

  # Excitation tests.
  # ROS-free: the robot files, the profile's signs, saturation (diffbot_sim_core run over it), box.
  catkin_add_gtest(excitation_test test/test_excitation.cpp)
  if(TARGET excitation_test)
    target_link_libraries(excitation_test ${PROJECT_NAME}_excitation ${catkin_LIBRARIES})
    target_compile_definitions(excitation_test PRIVATE DIFFBOT_BRINGUP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  endif()
  # excite.launch for config/robots/com_ahead.yaml with its own master: driver exit 0, bag closed,
  # every tick's wheel_cmd, odom and joint_states without a gap, efforts at r F_max both ways.
  add_rostest_gtest(excite_launch_test test/excite_launch.test test/test_excite_launch.cpp)
  target_link_libraries(excite_launch_test ${PROJECT_NAME}_excitation ${catkin_LIBRARIES})
  add_dependencies(excite_launch_test excite_driver ${catkin_EXPORTED_TARGETS})
  # Issue 12 end to end: excite.launch for each robot of config/robots, identify, validate.
  add_rostest_gtest(identify_excite_test test/identify_excite.test test/test_identify_excite.cpp)
  target_link_libraries(identify_excite_test ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES})
  add_dependencies(identify_excite_test excite_driver ${catkin_EXPORTED_TARGETS})
  # excite_driver as on a real robot: paced on the clock of a simulator at 4x real time, cmd_vel,
  # a 0.25 m box: bag closed, /cmd_vel ending at zero, efforts at r F_max both ways, in the box.
  add_rostest_gtest(excite_paced_test test/excite_paced.test test/test_excite_paced.cpp)
  target_link_libraries(excite_paced_test ${PROJECT_NAME}_excitation ${catkin_LIBRARIES})
  add_dependencies(excite_paced_test excite_driver ${catkin_EXPORTED_TARGETS})

  # Reliability tests.
  # The controller alone, the test as its simulator: odometry stops and returns; the controller's
  # /diagnostics turn ERROR, controller_state ODOM_TIMEOUT, wheel_cmd zero, then it recovers.
  add_rostest_gtest(reliability_odom_loss_test test/reliability_odom_loss.test test/test_reliability_odom_loss.cpp)
  target_link_libraries(reliability_odom_loss_test ${catkin_LIBRARIES})
  add_dependencies(reliability_odom_loss_test ${catkin_EXPORTED_TARGETS})
  # Rates of odom, joint_states and wheel_cmd at realtime_factor 1 and 5: rostest's hztest (average
  # rate in sim time) and reliability_rates_test (average and every interval on the header stamps).
  add_rostest_gtest(reliability_rates_test test/reliability_rates.test test/test_reliability_rates.cpp)
  target_link_libraries(reliability_rates_test ${catkin_LIBRARIES})
  add_dependencies(reliability_rates_test ${catkin_EXPORTED_TARGETS})
  add_rostest(test/reliability_rates_fast.test DEPENDENCIES reliability_rates_test)
  # A burst of goals (newest wins, clean preemption) and a killed, respawned controller.
  add_rostest_gtest(reliability_faults_test test/reliability_faults.test test/test_reliability_faults.cpp)
  target_link_libraries(reliability_faults_test ${catkin_LIBRARIES})
  add_dependencies(reliability_faults_test ${catkin_EXPORTED_TARGETS})
  add_rostest(test/reliability_faults_lockstep.test DEPENDENCIES reliability_faults_test)

  # Fleet tests.
  # fleet.launch with nodelets in lockstep, and as two paced processes.
  add_rostest_gtest(fleet_test test/fleet.test test/test_fleet.cpp)
  target_link_libraries(fleet_test ${catkin_LIBRARIES})
  add_dependencies(fleet_test ${catkin_EXPORTED_TARGETS})
  add_rostest(test/fleet_process.test DEPENDENCIES fleet_test)

  # rospy's SimpleActionClient at full lockstep speed: every goal ends, for the client too.
  add_rostest(test/action_soak.test)

  # Clock tests.
  # The test is the clock and a follower simulator (publish_clock false) follows it: nothing is
  # published before the first /clock and both nodes start within one period of it (with the
  # controller); the clock jumps back by 100 s and odometry and TF resume on the new timeline.
  add_rostest_gtest(reliability_clock_test test/reliability_clock_start.test test/test_reliability_clock.cpp)
  target_link_libraries(reliability_clock_test ${catkin_LIBRARIES})
  add_dependencies(reliability_clock_test ${catkin_EXPORTED_TARGETS})
  add_rostest(test/reliability_clock_jump.test DEPENDENCIES reliability_clock_test)

  # Description tests.
  # URDF <-> config/diffbot.yaml consistency (offline gtest; DIFFBOT_URDF / DIFFBOT_YAML override)
  find_package(urdf REQUIRED)
  catkin_add_gtest(description_urdf_test test/test_description_urdf.cpp)
  if(TARGET description_urdf_test)
    target_include_directories(description_urdf_test SYSTEM PRIVATE ${urdf_INCLUDE_DIRS})
    target_compile_definitions(description_urdf_test PRIVATE
      DIFFBOT_URDF_PATH="${CMAKE_CURRENT_SOURCE_DIR}/urdf/diffbot.urdf"
      DIFFBOT_YAML_PATH="${CMAKE_CURRENT_SOURCE_DIR}/config/diffbot.yaml"
      DIFFBOT_DESCRIPTION_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/scripts/diffbot_description.py")
    target_link_libraries(description_urdf_test ${urdf_LIBRARIES} ${YAML_CPP_LIBRARIES} ${catkin_LIBRARIES})
  endif()
  # path_publisher bookkeeping (offline gtest)
  catkin_add_gtest(path_publisher_test src/path_publisher.cpp test/test_path_publisher.cpp)
  if(TARGET path_publisher_test)
    target_include_directories(path_publisher_test PRIVATE src)
    target_link_libraries(path_publisher_test ${catkin_LIBRARIES})
  endif()
  # plot_results.py on a generated fixture (python unittest, JUnit XML via rosunit.unitrun)
  catkin_run_tests_target(python plot_results python-plot_results.xml
    COMMAND "${PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test/plot_results_test.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/python-plot_results.xml")
endif()
