<?xml version="1.0"?>
<package format="3">
  <name>diffbot_control</name>
  <version>0.1.0</version>
  <description>ROS-free posture control law of Cerkala et al. (2015), section III (after Aicardi et al. 1995), for a goal of any position and orientation, and posture_controller_node, which drives any differential-drive robot (wheel_cmd or cmd_vel) to a goal given on a topic, through the go_to_pose action or the move_base action; launch/controller.launch runs it alone.</description>
  <maintainer email="diffbot@example.com">diffbot developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>diffbot_msgs</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>geometry_msgs</depend>
  <depend>move_base_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>roscpp</depend>
  <depend>tf2</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>tf2_ros</depend>
  <test_depend>diffbot_description</test_depend>
  <test_depend>diffbot_sim</test_depend>
  <test_depend>diffbot_testing</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>yaml-cpp</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
