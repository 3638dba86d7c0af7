#include "run_checks.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace diffbot_identification
{
namespace detail
{
int saturatedSamples(const std::vector<Prediction>& pred, const RunData& data, double s, double r, double track,
                     double& max_error)
{
  int count = 0;
  max_error = 0.0;
  size_t j = 0;
  WheelSpeeds ref;
  for (size_t k = 0; k < pred.size(); ++k)
  {
    // The reference held just before the sample (as replay() computes the forces).
    while (j < data.references.size() && data.references[j].time < data.samples[k].time - kTimeEpsilon)
    {
      ref = data.references[j++].speeds;
    }
    const WheelSpeeds wheels = wheelSpeedsFromBody({ pred[k].state.v, pred[k].state.omega }, r, track);
    const double e = std::max(std::abs(ref.right - wheels.right), std::abs(ref.left - wheels.left));
    max_error = std::max(max_error, e);
    if (e > s)
    {
      ++count;
    }
  }
  return count;
}

std::string checkRun(const RunData& data, double r, double track, const Problem& problem)
{
  std::ostringstream msg;
  if (data.samples.size() < static_cast<size_t>(kMinSamples))
  {
    msg << "run too short: " << data.samples.size() << " odometry samples, at least " << kMinSamples << " needed";
    return msg.str();
  }
  const double duration = data.samples.back().time - data.samples.front().time;
  if (duration < kMinDuration)
  {
    msg << "run too short: " << duration << " s of odometry, at least " << kMinDuration << " s needed";
    return msg.str();
  }
  if (data.references.empty())
  {
    return "the run has no wheel references";
  }
  if (problem.peakV() < kMinPeakSpeed)
  {
    msg << "run too gentle: the robot never moved (peak |v| " << problem.peakV() << " m/s)";
    return msg.str();
  }
  // Odometry against the wheel speeds through r and L: the least-squares ratio of the two.
  double sv = 0.0, svw = 0.0, sw = 0.0, sww = 0.0;
  for (const Measurement& s : data.samples)
  {
    const BodyVelocity wheels = bodyFromWheelSpeeds(s.wheels, r, track);
    sv += wheels.v * wheels.v;
    svw += wheels.v * s.v;
    sw += wheels.omega * wheels.omega;
    sww += wheels.omega * s.omega;
  }
  const double ratio_v = sv > 0.0 ? svw / sv : 0.0;
  const double ratio_w = sw > 0.0 ? sww / sw : 1.0;
  const bool turned = problem.peakOmega() >= kMinPeakTurnRate;
  if (std::abs(ratio_v - 1.0) > kGeometryTolerance || (turned && std::abs(ratio_w - 1.0) > kGeometryTolerance))
  {
    msg << "wheel speeds and odometry disagree with the config's r = " << r << " m and L = " << track
        << " m: odometry v = " << ratio_v << " x r (w_R + w_L) / 2";
    if (turned)
    {
      msg << ", odometry omega = " << ratio_w << " x r (w_R - w_L) / L";
    }
    msg << " (more than " << kGeometryTolerance * 100.0 << " % from 1): is the config this robot's?";
    return msg.str();
  }
  return {};
}

}  // namespace detail
}  // namespace diffbot_identification
