// identify <bag> --config <robot.yaml> [--effort | --mass M --wheel-inertia J_w] [--output fitted.yaml]
//
// Fits the model's parameter groups to a recorded run (issue 12; docs/IDENTIFY.md), prints a
// table of what the data determined, and writes a robot file for config:=.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "identification.h"
#include "write_robot_file.h"
#include "run_bag.h"

namespace
{
using namespace diffbot_identification;

constexpr const char* kTool = "identify";
/// Significant digits of a standard error in the table [-].
constexpr int kErrorDigits = 2;
/// At most this many significant digits of a value [-].
constexpr int kMaxDigits = 10;

constexpr const char* kUsage =
    "usage: identify <bag> --config <robot.yaml> [--effort | --mass M --wheel-inertia J_w] [--output fitted.yaml]\n"
    "  --config FILE           the robot file the run was made with (r, L and the keys the fit does not fix)\n"
    "  --effort                fix the absolute values with the joint_states effort\n"
    "  --mass M                total mass m = m_c + 2 m_w [kg], with --wheel-inertia J_w [kg m^2]\n"
    "  --output FILE           write the fitted robot file (every key of diffbot.yaml, each commented)\n";

/// A value rounded to the digits its standard error supports.
std::string formatValue(double value, double se)
{
  if (!std::isfinite(value))
  {
    return "-";
  }
  int digits = kMaxDigits;
  if (std::isfinite(se) && se > 0.0 && value != 0.0)
  {
    const int magnitude = static_cast<int>(std::floor(std::log10(std::abs(value))));
    const int error_magnitude = static_cast<int>(std::floor(std::log10(se)));
    digits = std::clamp(magnitude - error_magnitude + kErrorDigits, 1, kMaxDigits);
  }
  std::ostringstream out;
  out << std::setprecision(digits) << value;
  return out.str();
}

std::string formatError(double se)
{
  if (!std::isfinite(se))
  {
    return "-";
  }
  std::ostringstream out;
  out << std::setprecision(kErrorDigits) << se;
  return out.str();
}

void printTable(const std::vector<Estimate>& rows)
{
  std::printf("  %-12s %-16s %-10s %-12s %s\n", "quantity", "value", "std.error", "unit", "status");
  for (const Estimate& e : rows)
  {
    const std::string status = e.determined ? ("determined" + (e.note.empty() ? "" : " (" + e.note + ")")) : e.note;
    std::printf("  %-12s %-16s %-10s %-12s %s\n", e.name.c_str(),
                e.determined ? formatValue(e.value, e.std_error).c_str() : "-",
                e.determined ? formatError(e.std_error).c_str() : "-", e.unit.c_str(), status.c_str());
  }
}

}  // namespace

int main(int argc, char** argv)
{
  Options options;
  std::string output;
  const std::vector<ToolOption> tool_options = {
    { "--effort", false, [&](const std::string&, std::string&) { options.use_effort = true; } },
    { "--mass", true,
      [&](const std::string& value, std::string& error) { options.total_mass = positiveNumber("--mass", value, error); } },
    { "--wheel-inertia", true,
      [&](const std::string& value, std::string& error) {
        options.wheel_inertia = positiveNumber("--wheel-inertia", value, error);
      } },
    { "--output", true, [&](const std::string& value, std::string&) { output = value; } },
  };
  const auto check = [&]() -> std::string {
    const std::string error = checkScaleOptions(options);
    return error.empty() ? checkWritable("--output", output) : error;
  };
  ToolInput input;
  if (const std::optional<int> status = startTool(kTool, kUsage, argc, argv, tool_options, check, input))
  {
    return *status;
  }
  const CommonArgs& common = input.args;
  const RobotFile& config = input.config;
  const BagRun& run = input.run;
  const double r = config.params.wheel_radius;
  const double track = config.params.wheel_separation;
  const Result result = identify(run.data, r, track, options);
  if (!result.error.empty())
  {
    return fail(kTool, kExitBadInput, common.bag + ": " + result.error);
  }

  std::printf("identify: %d samples over %.2f s from %s (references: %s; r = %g m, L = %g m from %s)\n",
              result.samples, result.duration, common.bag.c_str(), run.reference_topic.c_str(), r, track,
              common.config.c_str());
  std::printf("groups (M = m + 2 J_w / r^2, I = J + L^2 J_w / (2 r^2)):\n");
  printTable(result.group_table);
  std::printf("absolute values:\n");
  printTable(result.absolute_table);
  std::printf("fit residuals (RMS): v %.3g m/s, omega %.3g rad/s", result.rms_v, result.rms_omega);
  if (options.use_effort)
  {
    std::printf(", effort %.3g N m", result.rms_effort);
  }
  std::printf("; condition number %.3g; largest wheel-speed error %.3g rad/s\n", result.condition_number,
              result.max_wheel_error);

  if (output.empty())
  {
    return 0;
  }
  const Split split = splitIntoKeys(result, config.params, options);
  if (!split.error.empty())
  {
    return fail(kTool, kExitBadInput, split.error);
  }
  std::vector<std::string> header = {
    "Robot file fitted by `rosrun diffbot_identification identify` to " + common.bag + " (" + std::to_string(result.samples) +
        " samples), from the config " + common.config + ".",
    "Splitting convention (docs/IDENTIFY.md): M from the scale (effort, --mass/--wheel-inertia) or the config;",
    "m_w, J_m (and J_w without --wheel-inertia) from the config; the fitted groups give the rest.",
  };
  for (const Estimate& e : result.group_table)
  {
    header.push_back(e.name + " = " + (e.determined ? formatValue(e.value, e.std_error) + " +- " + formatError(e.std_error) + " " + e.unit : e.note));
  }
  const std::string error = writeRobotFile(output, config, split.params, split.source, header);
  if (!error.empty())
  {
    return fail(kTool, kExitBadInput, error);
  }
  std::printf("wrote %s\n", output.c_str());
  return 0;
}
