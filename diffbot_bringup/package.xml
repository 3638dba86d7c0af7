<?xml version="1.0"?>
<package format="3">
  <name>diffbot_bringup</name>
  <version>0.1.0</version>
  <description>Launch files, the shared parameter YAML, the robot description, rviz configuration, the scenario runner for the four-point experiment of Cerkala et al. (2015), plotting and recording tools, and the rostest integration tests of diffbot.</description>
  <maintainer email="diffbot@example.com">diffbot developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diffbot_msgs</depend>
  <depend>diffbot_sim</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>rosbag_storage</depend>
  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>sensor_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <build_depend>yaml-cpp</build_depend>
  <build_depend>diffbot_control</build_depend>
  <exec_depend>nodelet</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>yaml-cpp</exec_depend>
  <exec_depend>diffbot_control</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>ffmpeg</exec_depend>
  <exec_depend>imagemagick</exec_depend>
  <exec_depend>xvfb</exec_depend>
  <test_depend>diffbot_testing</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>urdf</test_depend>
  <test_depend>move_base_msgs</test_depend>
  <test_depend>rostopic</test_depend>
</package>
