cmake_minimum_required(VERSION 3.10)
project(diffbot_sim)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS
  diagnostic_updater
  diffbot_msgs
  geometry_msgs
  nav_msgs
  rosgraph_msgs
  roscpp
  sensor_msgs
  std_srvs
  tf2
  tf2_geometry_msgs
  tf2_ros
)
find_package(Eigen3 REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES diffbot_sim_core diffbot_sim_params
  CATKIN_DEPENDS diffbot_msgs roscpp
  DEPENDS EIGEN3
)

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})

# ROS-free model library: parameters, eq 1-16, RK4.
add_library(diffbot_sim_core
  src/model_params.cpp
  src/diff_drive_model.cpp
  src/simulator.cpp
)

# Parameter reading from the ROS parameter server, shared by the nodes of every package.
add_library(diffbot_sim_params src/param_reader.cpp)
target_link_libraries(diffbot_sim_params diffbot_sim_core ${catkin_LIBRARIES})
add_dependencies(diffbot_sim_params ${catkin_EXPORTED_TARGETS})

add_executable(diffbot_sim_node
  src/diffbot_sim_node.cpp
  src/sim_node.cpp
)
target_link_libraries(diffbot_sim_node diffbot_sim_core diffbot_sim_params ${catkin_LIBRARIES})
add_dependencies(diffbot_sim_node ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})

install(TARGETS diffbot_sim_core diffbot_sim_params diffbot_sim_node
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/
  DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION}
)

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_diff_drive_model test/test_diff_drive_model.cpp)
  target_link_libraries(test_diff_drive_model diffbot_sim_core)

  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(bench_diff_drive_model test/bench_diff_drive_model.cpp)
    target_link_libraries(bench_diff_drive_model diffbot_sim_core benchmark::benchmark)
    set_target_properties(bench_diff_drive_model PROPERTIES EXCLUDE_FROM_ALL FALSE)
  endif()
endif()
