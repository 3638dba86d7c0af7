cmake_minimum_required(VERSION 3.10)
project(diffbot_description)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED)

# Nothing to compile: the robot (config/diffbot.yaml, the one source of truth of its parameters),
# the test robots (config/robots/*.yaml), the URDF and its generator, the rviz config. Packages that
# read these files at build time (their tests) find them through diffbot_description_CONFIG_DIR and
# diffbot_description_URDF_DIR (cmake/diffbot_description-extras.cmake.in), at run time through
# $(find diffbot_description) or ros::package::getPath.
catkin_package(CFG_EXTRAS ${PROJECT_NAME}-extras.cmake)

catkin_install_python(PROGRAMS scripts/${PROJECT_NAME}.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config rviz urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # URDF <-> config/diffbot.yaml consistency (offline gtest; DIFFBOT_URDF / DIFFBOT_YAML override)
  find_package(urdf REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(YAML_CPP REQUIRED yaml-cpp)
  catkin_add_gtest(description_urdf_test test/test_description_urdf.cpp)
  if(TARGET description_urdf_test)
    target_include_directories(description_urdf_test SYSTEM PRIVATE ${urdf_INCLUDE_DIRS} ${YAML_CPP_INCLUDE_DIRS})
    target_compile_definitions(description_urdf_test PRIVATE
      DIFFBOT_URDF_PATH="${PROJECT_SOURCE_DIR}/urdf/diffbot.urdf"
      DIFFBOT_YAML_PATH="${PROJECT_SOURCE_DIR}/config/diffbot.yaml"
      DIFFBOT_DESCRIPTION_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/${PROJECT_NAME}.py")
    target_link_libraries(description_urdf_test ${urdf_LIBRARIES} ${YAML_CPP_LIBRARIES})
  endif()
endif()
