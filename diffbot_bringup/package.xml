<?xml version="1.0"?>
<package format="3">
  <name>diffbot_bringup</name>
  <version>0.1.0</version>
  <description>Every launch entry point of diffbot (sim, diffbot, four_points, fleet, excite), the path publisher for rviz, the fleet's goals, the offline rviz recording, and the system-level rostests that start those launch files.</description>
  <maintainer email="diffbot@example.com">diffbot developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>diffbot_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>roscpp</depend>
  <depend>visualization_msgs</depend>
  <build_depend>actionlib</build_depend>
  <build_depend>actionlib_msgs</build_depend>
  <build_depend>diagnostic_msgs</build_depend>
  <build_depend>rosbag_storage</build_depend>
  <build_depend>sensor_msgs</build_depend>
  <build_depend>std_srvs</build_depend>
  <build_depend>tf2</build_depend>
  <build_depend>tf2_geometry_msgs</build_depend>
  <build_depend>tf2_ros</build_depend>
  <exec_depend>diffbot_control</exec_depend>
  <exec_depend>diffbot_description</exec_depend>
  <exec_depend>diffbot_experiments</exec_depend>
  <exec_depend>diffbot_identification</exec_depend>
  <exec_depend>diffbot_sim</exec_depend>
  <exec_depend>nodelet</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>ffmpeg</exec_depend>
  <exec_depend>imagemagick</exec_depend>
  <exec_depend>xvfb</exec_depend>
  <test_depend>diffbot_control</test_depend>
  <test_depend>diffbot_description</test_depend>
  <test_depend>diffbot_experiments</test_depend>
  <test_depend>diffbot_identification</test_depend>
  <test_depend>diffbot_sim</test_depend>
  <test_depend>diffbot_testing</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>move_base_msgs</test_depend>
  <test_depend>rostopic</test_depend>
  <test_depend>yaml-cpp</test_depend>
</package>
