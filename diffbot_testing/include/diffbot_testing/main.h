#pragma once

// The rostest main: gtest and ros::init with the test's node name, a node handle that keeps the
// node up between the tests, RUN_ALL_TESTS.
//
//   DIFFBOT_ROSTEST_MAIN("my_test")
// or, with something to do after the tests (given RUN_ALL_TESTS' result, while the node is up):
//   int main(int argc, char** argv) { return diffbot_testing::runRostests(argc, argv, "my_test", after); }

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <filesystem>
#include <functional>
#include <string>
#include <system_error>

namespace diffbot_testing
{

/**
 * \brief Runs the gtests of a rostest node.
 * \param argc, argv the process's arguments (gtest's and ROS's own are taken out)
 * \param node_name the test node's name for ros::init
 * \param after called with RUN_ALL_TESTS' result before the node shuts down (may be empty)
 * \return RUN_ALL_TESTS' result
 */
inline int runRostests(int argc, char** argv, const std::string& node_name,
                       const std::function<void(int)>& after = {})
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, node_name);
  ros::NodeHandle nh;  // keeps the node up between the tests
  const int result = RUN_ALL_TESTS();
  if (after)
  {
    after(result);
  }
  return result;
}

/**
 * \brief After the tests: a passing run removes the directory named by the private parameter
 *        ~results_dir; a failing one keeps it for inspection.
 * \param result RUN_ALL_TESTS' result
 */
inline void removeResultsDirIfPassed(int result)
{
  std::string results_dir;
  if (result == 0 && ros::NodeHandle("~").getParam("results_dir", results_dir) && !results_dir.empty())
  {
    std::error_code ec;
    std::filesystem::remove_all(results_dir, ec);
  }
}

}  // namespace diffbot_testing

/// Defines main() of a rostest gtest executable whose node is named `node_name`.
#define DIFFBOT_ROSTEST_MAIN(node_name)                                                                            \
  int main(int argc, char** argv)                                                                                  \
  {                                                                                                                \
    return diffbot_testing::runRostests(argc, argv, node_name);                                                    \
  }
