<?xml version="1.0"?>
<package format="3">
  <name>diffbot_testing</name>
  <version>0.1.0</version>
  <description>Header-only test kit shared by the diffbot packages' rostests: waiting on a condition with a deadline, goal builders, one fake world (/clock and the odometry of a kinematic robot driven by wheel_cmd or cmd_vel), watches of /rosout, diagnostics and action goals, and the rostest main.</description>
  <maintainer email="diffbot@example.com">diffbot developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_export_depend>actionlib_msgs</build_export_depend>
  <build_export_depend>diagnostic_msgs</build_export_depend>
  <build_export_depend>diffbot_msgs</build_export_depend>
  <build_export_depend>geometry_msgs</build_export_depend>
  <build_export_depend>gtest</build_export_depend>
  <build_export_depend>nav_msgs</build_export_depend>
  <build_export_depend>roscpp</build_export_depend>
  <build_export_depend>rosgraph_msgs</build_export_depend>
  <build_export_depend>std_srvs</build_export_depend>
  <build_export_depend>tf2</build_export_depend>
  <build_export_depend>tf2_geometry_msgs</build_export_depend>
</package>
