#pragma once

#include <diffbot_msgs/param_reader.h>

#include "diffbot_sim/model_params.h"

namespace diffbot_sim
{

using diffbot_msgs::ParamReader;
using diffbot_msgs::readFleet;

/**
 * \brief Reads every physical key of ModelParams and validates the result.
 * \param reader reader on the robot's namespace; failures are recorded in it
 * \param[out] params the physical parameters
 * \return reader.ok() after the reads and ModelParams::validate()
 */
bool readModelParams(ParamReader& reader, ModelParams& params);

}  // namespace diffbot_sim
