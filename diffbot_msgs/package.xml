<?xml version="1.0"?>
<package format="3">
  <name>diffbot_msgs</name>
  <version>0.1.0</version>
  <description>Messages, services and actions of the diffbot differential-drive simulator and posture controller, and the header-only helpers every diffbot package shares: planar poses and velocities (ROS-free) the parameter reader, and the lockstep host where the simulator and controller nodelets of one manager share a thread.</description>
  <maintainer email="diffbot@example.com">diffbot developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>actionlib_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <depend>roscpp</depend>
  <depend>rosgraph_msgs</depend>
  <build_export_depend>xmlrpcpp</build_export_depend>
  <build_export_depend>yaml-cpp</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rostopic</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>yaml-cpp</test_depend>
</package>
