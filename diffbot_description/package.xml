<?xml version="1.0"?>
<package format="3">
  <name>diffbot_description</name>
  <version>0.1.0</version>
  <description>The diffbot robot of Cerkala et al. (2015): config/diffbot.yaml (its parameters, the one source of truth the simulator, the controller and the tools read), the test robots of config/robots, the URDF and its generator for another base frame, and the rviz configuration.</description>
  <maintainer email="diffbot@example.com">diffbot developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>python3</exec_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>urdf</test_depend>
  <test_depend>yaml-cpp</test_depend>
</package>
