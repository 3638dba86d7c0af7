<?xml version="1.0"?>
<package format="3">
  <name>diffbot_experiments</name>
  <version>0.1.0</version>
  <description>Experiments on the diffbot robot of Cerkala et al. (2015): the scenario runner of the four-point experiment (goals through the go_to_pose action, one CSV per goal, a summary), the batch engine (the simulator and controller cores in lockstep in one process, bit for bit the nodes' runs), the sweep over a grid of starts and gain sets, and the plots of both.</description>
  <maintainer email="diffbot@example.com">diffbot developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diffbot_control</depend>
  <depend>diffbot_msgs</depend>
  <depend>diffbot_sim</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>sensor_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>yaml-cpp</depend>
  <exec_depend>diffbot_description</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>diffbot_description</test_depend>
  <test_depend>diffbot_testing</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rosunit</test_depend>
</package>
