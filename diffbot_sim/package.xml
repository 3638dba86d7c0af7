<?xml version="1.0"?>
<package format="3">
  <name>diffbot_sim</name>
  <version>0.1.0</version>
  <description>ROS-free model of the differential-drive robot of Cerkala et al. (2015) (kinematics, dynamics, internal wheel loop, RK4) and diffbot_sim_node (also a nodelet), which simulates one robot or a fleet and publishes odometry, TF, joint states and /clock.</description>
  <maintainer email="diffbot@example.com">diffbot developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <depend>diffbot_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>rosgraph_msgs</depend>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2</depend>
  <depend>tf2_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>yaml-cpp</depend>
  <test_depend>diffbot_description</test_depend>
  <test_depend>diffbot_testing</test_depend>
  <test_depend>robot_state_publisher</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rostopic</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>benchmark</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
