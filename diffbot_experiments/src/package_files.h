#pragma once

// The shipped files sweep and tune default to, found through the packages (rospack): one lookup
// for both tools.

#include <ros/package.h>

#include <filesystem>
#include <string>

namespace diffbot_experiments
{

/// \brief The package's file `relative`, or empty when the package is not found.
inline std::string packageFile(const std::string& package, const std::string& relative)
{
  const std::string path = ros::package::getPath(package);
  return path.empty() ? std::string() : path + "/" + relative;
}

/// \brief diffbot_control's shipped controller file, loaded before the robot's; empty when not found.
inline std::string shippedControllerFile()
{
  return packageFile("diffbot_control", "config/posture_controller.yaml");
}

/**
 * \brief A grid given by a bare name (no folder) that is no file here: the shipped
 *        config/sweeps/ one of that name, with ".yaml" added when it has no extension; otherwise
 *        the path as given.
 */
inline std::string gridPath(const std::string& given)
{
  if (given.find('/') != std::string::npos || std::filesystem::exists(given))
  {
    return given;
  }
  const std::string name = std::filesystem::path(given).has_extension() ? given : given + ".yaml";
  const std::string shipped = packageFile("diffbot_experiments", "config/sweeps/" + name);
  return !shipped.empty() && std::filesystem::exists(shipped) ? shipped : given;
}

}  // namespace diffbot_experiments
