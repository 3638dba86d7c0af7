#pragma once

// Running a command-line tool of ours from a test: its exit status, stdout and stderr; and a
// temporary directory for its files. ROS-free.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

namespace diffbot_testing
{

/// \brief A fresh empty directory under the system's temporary directory, removed with its files by the destructor.
class TempDir
{
public:
  /// \param prefix the start of the directory's name
  explicit TempDir(const std::string& prefix)
  {
    std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
    if (::mkdtemp(pattern.data()) != nullptr)
    {
      path_ = pattern;
    }
  }
  ~TempDir()
  {
    std::error_code ec;
    if (!path_.empty())
    {
      std::filesystem::remove_all(path_, ec);
    }
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  /// \brief The directory, or empty when it could not be made.
  const std::string& path() const { return path_; }

private:
  std::string path_;
};

/// \brief What a tool did.
struct ToolRun
{
  int exit_code = -1;  ///< its exit status, -1 when it did not exit normally
  std::string out;     ///< its standard output
  std::string err;     ///< its standard error
};

/// \brief A file's whole text, or empty when it cannot be read.
inline std::string readFile(const std::string& path)
{
  std::ifstream file(path);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

/**
 * \brief Runs a shell command, its output captured in files of `dir`, and waits for it.
 * \param command the command line (quote its arguments)
 * \param dir a writable directory for the captured output
 */
inline ToolRun runTool(const std::string& command, const std::string& dir)
{
  const std::string out = dir + "/tool_stdout.txt";
  const std::string err = dir + "/tool_stderr.txt";
  const int status = std::system((command + " >'" + out + "' 2>'" + err + "'").c_str());
  ToolRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = readFile(out);
  run.err = readFile(err);
  return run;
}

}  // namespace diffbot_testing
