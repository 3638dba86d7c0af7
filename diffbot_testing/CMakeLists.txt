cmake_minimum_required(VERSION 3.10)
project(diffbot_testing)

find_package(catkin REQUIRED)

# Header-only: the kit's headers are compiled into each package's test executables.
catkin_package(
  INCLUDE_DIRS include
  CATKIN_DEPENDS
    actionlib_msgs
    diagnostic_msgs
    diffbot_msgs
    geometry_msgs
    nav_msgs
    roscpp
    rosgraph_msgs
    std_srvs
    tf2
    tf2_geometry_msgs
)

install(DIRECTORY include/${PROJECT_NAME}/
  DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION}
)
