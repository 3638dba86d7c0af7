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
  geometry_msgs
  nav_msgs
  rosbag_storage
  roscpp
  sensor_msgs
  std_srvs
  tf2
  tf2_geometry_msgs
  tf2_ros
  visualization_msgs
)

# Nothing is exported: the launch entry points, path_publisher and the scripts. The nodes the launch
# files start are those of diffbot_sim, diffbot_control, diffbot_identification and diffbot_experiments
# (exec_depend); the robot comes from diffbot_description.
catkin_package(CATKIN_DEPENDS
  diffbot_msgs
  geometry_msgs
  nav_msgs
  roscpp
  visualization_msgs
)

include_directories(${catkin_INCLUDE_DIRS})

# Visualisation nodes.
# path_publisher: odom -> nav_msgs/Path for rviz (src/path_publisher.h)
add_executable(path_publisher src/path_publisher.cpp src/path_publisher_node.cpp)
add_dependencies(path_publisher ${catkin_EXPORTED_TARGETS})
target_link_libraries(path_publisher ${catkin_LIBRARIES})
install(TARGETS path_publisher RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# Goals for a fleet; rviz recording of a bag on a virtual display
catkin_install_python(PROGRAMS scripts/fleet_goals.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(PROGRAMS scripts/excite scripts/record_rviz.sh DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY launch
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}
)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # diffbot_testing: the header-only test kit the rostests share (waits, goals, watches, the fake
  # world, the rostest main); test/: this package's own helpers (scenario CSVs and runs).
  find_package(diffbot_testing REQUIRED)
  include_directories(test ${diffbot_testing_INCLUDE_DIRS})
  # The capabilities these system tests check against their launch files' runs: the scenario files
  # and batch engine (diffbot_experiments), the excitation profile (diffbot_identification).
  find_package(diffbot_control REQUIRED)
  find_package(diffbot_description REQUIRED)
  find_package(diffbot_experiments REQUIRED)
  find_package(diffbot_identification REQUIRED)
  find_package(diffbot_sim REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(YAML_CPP REQUIRED yaml-cpp)
  include_directories(${diffbot_experiments_INCLUDE_DIRS} ${diffbot_identification_INCLUDE_DIRS})
  include_directories(SYSTEM ${YAML_CPP_INCLUDE_DIRS})

  # path_publisher on sim time without a /clock: its time is the odometry's.
  add_rostest_gtest(path_publisher_node_test test/path_publisher_node.test test/test_path_publisher_node.cpp)
  target_link_libraries(path_publisher_node_test ${catkin_LIBRARIES})
  add_dependencies(path_publisher_node_test path_publisher ${catkin_EXPORTED_TARGETS})
  # Simulators and controllers together.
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
  # The same with the simulated TurtleBot3 Burger (diffbot_description/config/robots/turtlebot3_burger.yaml).
  add_rostest(test/cmd_vel_burger.test DEPENDENCIES cmd_vel_output_test)

  # Scenario tests.
  # Bound to the nodes: four_points.launch in lockstep and the batch engine on the same starts
  # (test/batch_engine_points.yaml: the four paper points and three more), the same summary rows to the bit.
  add_rostest_gtest(batch_engine_nodes_test test/batch_engine_nodes.test test/test_batch_engine_nodes.cpp)
  target_link_libraries(batch_engine_nodes_test ${diffbot_experiments_LIBRARIES} ${catkin_LIBRARIES})
  add_dependencies(batch_engine_nodes_test ${catkin_EXPORTED_TARGETS})
  # The same from a start off the origin, turned (test/batch_engine_start.yaml).
  add_rostest(test/batch_engine_start.test DEPENDENCIES batch_engine_nodes_test)
  # The same with tuned gains: the paper's four points on the heavy robot with
  # diffbot_experiments/config/tuned/heavy.yaml as four_points.launch's controller_config.
  add_rostest(test/tuned_four_points.test DEPENDENCIES batch_engine_nodes_test)

  # four_points.launch in a namespace: all four goals reached, CSV headers and columns.
  add_rostest_gtest(scenario_four_points_test test/scenario_four_points.test test/test_scenario_four_points.cpp)
  target_link_libraries(scenario_four_points_test ${diffbot_experiments_LIBRARIES} ${catkin_LIBRARIES})
  add_dependencies(scenario_four_points_test ${catkin_EXPORTED_TARGETS})

  # The runner's exit code when run directly (0 reached, 1 missed, 2 bad scenario).
  add_rostest_gtest(scenario_exit_code_test test/scenario_exit_code.test test/test_scenario_exit_code.cpp)
  target_link_libraries(scenario_exit_code_test ${catkin_LIBRARIES})
  add_dependencies(scenario_exit_code_test ${catkin_EXPORTED_TARGETS})
  target_compile_definitions(scenario_exit_code_test PRIVATE
    SCENARIO_RUNNER_EXE="${diffbot_experiments_PREFIX}/${CATKIN_GLOBAL_LIBEXEC_DESTINATION}/diffbot_experiments/scenario_runner")

  # Lockstep repeatability: four_points.launch twice in lockstep at full speed (each with its own
  # master), byte-identical goal_*.csv and summary.csv; bounds the wall time of one run.
  add_rostest_gtest(lockstep_repeat_test test/lockstep_repeat.test test/test_lockstep_repeat.cpp)
  target_link_libraries(lockstep_repeat_test ${catkin_LIBRARIES})
  add_dependencies(lockstep_repeat_test ${catkin_EXPORTED_TARGETS})
  # Lockstep under a stalled controller (SIGSTOP for 3 s in goal A, and during start-up): the
  # CSVs are byte-identical to an undisturbed run's.
  add_rostest_gtest(lockstep_stall_test test/lockstep_stall_goal.test test/test_lockstep_stall.cpp)
  target_link_libraries(lockstep_stall_test ${catkin_LIBRARIES})
  add_dependencies(lockstep_stall_test ${catkin_EXPORTED_TARGETS})
  add_rostest(test/lockstep_stall_startup.test DEPENDENCIES lockstep_stall_test)
  # A shared master: the Burger's controller.launch, then the four-point experiment of a faster
  # robot in the same namespace, gives the fresh master's summary.csv byte for byte.
  add_rostest_gtest(shared_master_test test/shared_master.test test/test_shared_master.cpp)
  target_link_libraries(shared_master_test ${catkin_LIBRARIES})
  add_dependencies(shared_master_test ${catkin_EXPORTED_TARGETS})

  # Excitation tests.
  # excite.launch for config/robots/com_ahead.yaml with its own master: driver exit 0, bag closed,
  # every tick's wheel_cmd, odom and joint_states without a gap, efforts at r F_max both ways.
  add_rostest_gtest(excite_launch_test test/excite_launch.test test/test_excite_launch.cpp)
  target_link_libraries(excite_launch_test ${diffbot_identification_LIBRARIES} ${catkin_LIBRARIES})
  add_dependencies(excite_launch_test ${catkin_EXPORTED_TARGETS})
  # Issue 12 end to end: excite.launch for each robot of config/robots, identify, validate.
  add_rostest_gtest(identify_excite_test test/identify_excite.test test/test_identify_excite.cpp)
  target_link_libraries(identify_excite_test ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES})
  add_dependencies(identify_excite_test ${catkin_EXPORTED_TARGETS})
  # excite_driver as on a real robot: paced on the clock of a simulator at 4x real time, cmd_vel,
  # a 0.25 m box: bag closed, /cmd_vel ending at zero, efforts at r F_max both ways, in the box.
  add_rostest_gtest(excite_paced_test test/excite_paced.test test/test_excite_paced.cpp)
  target_link_libraries(excite_paced_test ${diffbot_identification_LIBRARIES} ${catkin_LIBRARIES})
  add_dependencies(excite_paced_test ${catkin_EXPORTED_TARGETS})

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

  # The defaults in code (diffbot_sim's SimSettings, the test robot of diffbot_testing) against the
  # robot's file (diffbot_description) and the controller's control_rate (diffbot_control): a
  # value changed in one place only fails here, where every package is in reach.
  if(diffbot_control_SOURCE_PREFIX)
    set(controller_yaml "${diffbot_control_SOURCE_PREFIX}/config/posture_controller.yaml")
  else()
    set(controller_yaml "${diffbot_control_PREFIX}/share/diffbot_control/config/posture_controller.yaml")
  endif()
  # The recording command (scripts/excite) from a temporary folder: ./run.bag, and exit 2 with one
  # line for a bag in a missing folder or a missing robot file. It starts its own master.
  catkin_add_gtest(test_excite_command test/test_excite_command.cpp)
  if(TARGET test_excite_command)
    target_link_libraries(test_excite_command GTest::gtest_main)
    target_compile_definitions(test_excite_command PRIVATE DIFFBOT_CONFIG_DIR="${diffbot_description_CONFIG_DIR}")
  endif()
  catkin_add_gtest(test_sim_defaults test/test_sim_defaults.cpp)
  if(TARGET test_sim_defaults)
    target_include_directories(test_sim_defaults PRIVATE ${diffbot_sim_INCLUDE_DIRS})
    target_link_libraries(test_sim_defaults ${diffbot_sim_LIBRARIES} ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES}
      GTest::gtest_main)
    get_filename_component(controller_config_dir "${controller_yaml}" DIRECTORY)
    target_compile_definitions(test_sim_defaults PRIVATE DIFFBOT_YAML_PATH="${diffbot_description_CONFIG_DIR}/diffbot.yaml"
      DIFFBOT_CONTROLLER_YAML_PATH="${controller_yaml}"
      DIFFBOT_BURGER_YAML_PATH="${diffbot_description_CONFIG_DIR}/robots/turtlebot3_burger.yaml"
      DIFFBOT_CONTROLLER_BURGER_YAML_PATH="${controller_config_dir}/turtlebot3_burger.yaml")
  endif()
  # path_publisher bookkeeping (offline gtest)
  catkin_add_gtest(path_publisher_test src/path_publisher.cpp test/test_path_publisher.cpp)
  if(TARGET path_publisher_test)
    target_include_directories(path_publisher_test PRIVATE src)
    target_link_libraries(path_publisher_test ${catkin_LIBRARIES})
  endif()
endif()
