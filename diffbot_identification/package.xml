<?xml version="1.0"?>
<package format="3">
  <name>diffbot_identification</name>
  <version>0.1.0</version>
  <description>Fitting the diffbot model of Cerkala et al. (2015) to a robot: the excitation profile and excite_driver (in lockstep with the simulator, or paced on a real robot in a box), identify (the parameter groups from a recorded run, written as a robot file) and validate (the run replayed through the fitted model, prediction errors, plot_validation.py).</description>
  <maintainer email="diffbot@example.com">diffbot developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <depend>diagnostic_msgs</depend>
  <depend>diffbot_msgs</depend>
  <depend>diffbot_sim</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>rosbag</depend>
  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>sensor_msgs</depend>
  <depend>tf2</depend>
  <depend>yaml-cpp</depend>
  <exec_depend>diffbot_description</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <test_depend>diffbot_description</test_depend>
  <test_depend>diffbot_testing</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rosunit</test_depend>
</package>
