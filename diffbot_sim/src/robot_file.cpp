#include "diffbot_sim/robot_file.h"

#include <diffbot_msgs/yaml_params.h>

#include <cmath>
#include <sstream>

namespace diffbot_sim
{

bool readModelParams(diffbot_msgs::ParamReader& reader, ModelParams& params)
{
  for (const ModelParamKey& key : modelParamKeys())
  {
    reader.readDouble(key.name, params.*key.member);
  }
  if (reader.ok())
  {
    reader.fail(params.validate());
  }
  return reader.ok();
}

std::string loadRobotFile(const std::string& path, RobotFile& robot)
{
  RobotFile read;
  read.path = path;
  const std::string error = diffbot_msgs::loadYamlKeys({ path }, read.keys);
  if (!error.empty())
  {
    return "robot file " + error;
  }
  diffbot_msgs::ParamReader reader(read.keys);
  readModelParams(reader, read.params);
  reader.readDouble("max_wheel_speed", read.max_wheel_speed);
  if (reader.ok() && !(read.max_wheel_speed > 0.0))
  {
    std::ostringstream text;
    text << "parameter 'max_wheel_speed' = " << read.max_wheel_speed << " is invalid: it must be a finite number > 0";
    reader.fail(text.str());
  }
  if (!reader.ok())
  {
    return "robot file " + path + ": " + reader.error();
  }
  robot = read;
  return {};
}

}  // namespace diffbot_sim
