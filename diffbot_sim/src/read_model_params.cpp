#include "read_model_params.h"

namespace diffbot_sim
{

bool readModelParams(ParamReader& reader, ModelParams& params)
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

}  // namespace diffbot_sim
