// The recording command of docs/IDENTIFY.md, `rosrun diffbot_bringup excite bag:=... [config:=...]`:
// relative paths are the caller's folder's, and its exit status says whether a complete bag was
// written. It starts its own master on a free port (sim:=true), so no ROS master is needed here.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <diffbot_testing/tool_run.h>

namespace
{
using diffbot_testing::readFile;
using diffbot_testing::runTool;
using diffbot_testing::TempDir;

/// A rosbag 2.0 file starts with this line.
constexpr const char* kBagMagic = "#ROSBAG V2.0\n";

/// `cd <dir> && rosrun diffbot_bringup excite <arguments>`
diffbot_testing::ToolRun excite(const TempDir& dir, const std::string& arguments)
{
  return runTool("cd '" + dir.path() + "' && rosrun diffbot_bringup excite " + arguments, dir.path());
}

TEST(ExciteCommand, ARelativeBagIsWrittenInTheCallersFolder)
{
  const TempDir dir("diffbot_excite_command");
  ASSERT_FALSE(dir.path().empty());
  std::filesystem::copy_file(std::string(DIFFBOT_CONFIG_DIR) + "/robots/heavy.yaml", dir.path() + "/my_robot.yaml");
  const diffbot_testing::ToolRun run = excite(dir, "bag:=run.bag config:=my_robot.yaml");
  EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
  const std::string bag = readFile(dir.path() + "/run.bag");
  EXPECT_EQ(bag.substr(0, std::string(kBagMagic).size()), kBagMagic) << "no bag in " << dir.path();
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/run.bag.active"));
  EXPECT_NE(run.out.find("excite: wrote " + dir.path() + "/run.bag"), std::string::npos) << run.out;
  EXPECT_EQ(run.out.find("waiting for"), std::string::npos) << "the start's waiting lines are not the user's: " << run.out;
  EXPECT_EQ(run.out.find("REQUIRED process"), std::string::npos) << run.out;
}

TEST(ExciteCommand, ABagInAMissingFolderIsRefusedWithOneLine)
{
  const TempDir dir("diffbot_excite_command");
  ASSERT_FALSE(dir.path().empty());
  for (const std::string& arguments : { std::string("bag:=/nonexistent/dir/x.bag"), std::string("bag:=x.bag config:=none.yaml"),
                                        std::string("config:=none.yaml") })
  {
    const diffbot_testing::ToolRun run = excite(dir, arguments);
    EXPECT_EQ(run.exit_code, 2) << arguments << "\n" << run.err;
    EXPECT_TRUE(run.out.empty()) << arguments << "\n" << run.out;
    ASSERT_FALSE(run.err.empty()) << arguments;
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << "more than one line: " << run.err;
  }
}

}  // namespace
