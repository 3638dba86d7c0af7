#pragma once

// Finding and running one of our Python scripts (plots) from a C++ tool: the tools write CSV, the
// scripts draw it with matplotlib. Header-only, ROS-free (the caller passes its package's path).

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace diffbot_msgs
{

/// The interpreter of our scripts: Debian's, which has the ROS and matplotlib modules.
constexpr const char* kPython = "/usr/bin/python3";

/**
 * \brief Where a script is: beside the running executable (catkin installs a package's scripts and
 *        executables in one folder), else in `package_path`/scripts (a devel space).
 * \param name the script's file name
 * \param package_path the package's source or share folder (e.g. ros::package::getPath()); may be empty
 * \return its path, or empty when it is in neither place
 */
inline std::string findScript(const std::string& name, const std::string& package_path)
{
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec && std::filesystem::exists(self.parent_path() / name, ec))
  {
    return (self.parent_path() / name).string();
  }
  const std::filesystem::path beside_sources = std::filesystem::path(package_path) / "scripts" / name;
  if (!package_path.empty() && std::filesystem::exists(beside_sources, ec))
  {
    return beside_sources.string();
  }
  return {};
}

/**
 * \brief Runs kPython with a script and its arguments, and waits for it.
 * \param script the script's path
 * \param args its arguments
 * \return its exit status, or -1 when it could not be started or did not exit normally
 */
inline int runPythonScript(const std::string& script, const std::vector<std::string>& args)
{
  std::vector<std::string> words{ kPython, script };
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& word : words)
  {
    argv.push_back(word.data());
  }
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0)
  {
    execv(kPython, argv.data());
    _exit(127);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status))
  {
    return -1;
  }
  return WEXITSTATUS(status);
}

}  // namespace diffbot_msgs
