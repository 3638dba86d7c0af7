// validate <bag> --config <fitted.yaml> [--csv out.csv] [--png out.png] [--max-position-error METRES]
//
// Replays the bag's wheel references through the model with the robot file's parameters, from
// the first sample's measured state, and reports how far the prediction is from the measured
// odometry (issue 12; docs/IDENTIFY.md). The PNG is drawn by scripts/plot_validation.py from the CSV.

#include <ros/package.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "cli.h"
#include "diffbot_msgs/python_script.h"
#include "identification.h"
#include <diffbot_sim/robot_file.h>
#include "run_bag.h"

namespace
{
using namespace diffbot_identification;

constexpr const char* kTool = "validate";
constexpr int kExitOverBound = 3;
constexpr const char* kPlotScript = "plot_validation.py";

constexpr const char* kUsage =
    "usage: validate <bag> --config <fitted.yaml> [--csv out.csv] [--png out.png] [--max-position-error M]\n"
    "  --config FILE             the robot file to replay the references through\n"
    "  --csv FILE                measured and predicted t, v, omega, x, y, yaw per sample\n"
    "  --png FILE                plot of measured vs predicted v, omega and path (needs python3-matplotlib)\n"
    "  --max-position-error M    exit 3 when the predicted path leaves the measured one by more [m]\n";

bool writeCsv(const std::string& path, const RunData& data, const Validation& v)
{
  std::ofstream out(path);
  out << "t,v_measured,v_predicted,omega_measured,omega_predicted,x_measured,y_measured,x_predicted,y_predicted,"
         "yaw_measured,yaw_predicted\n";
  out.precision(9);
  for (size_t k = 0; k < data.samples.size(); ++k)
  {
    const Measurement& s = data.samples[k];
    const auto& p = v.predicted[k].state;
    out << s.time << ',' << s.v << ',' << p.v << ',' << s.omega << ',' << p.omega << ',' << s.x << ',' << s.y << ','
        << p.x << ',' << p.y << ',' << s.yaw << ',' << p.phi << '\n';
  }
  out.close();
  return static_cast<bool>(out);
}

/// A file of its own under the temporary directory, removed by the destructor.
class ScratchFile
{
public:
  /// \param prefix the start of its name; empty: no file
  explicit ScratchFile(const std::string& prefix)
  {
    if (prefix.empty())
    {
      return;
    }
    std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX.csv")).string();
    const int fd = ::mkstemps(pattern.data(), 4);
    if (fd >= 0)
    {
      ::close(fd);
      path_ = pattern;
    }
  }
  ~ScratchFile()
  {
    if (!path_.empty())
    {
      std::remove(path_.c_str());
    }
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
  const std::string& path() const { return path_; }

private:
  std::string path_;
};

}  // namespace

int main(int argc, char** argv)
{
  std::string csv;
  std::string png;
  double max_position_error = 0.0;
  const std::vector<ToolOption> tool_options = {
    { "--csv", true, [&](const std::string& value, std::string&) { csv = value; } },
    { "--png", true, [&](const std::string& value, std::string&) { png = value; } },
    { "--max-position-error", true,
      [&](const std::string& value, std::string& error) {
        max_position_error = positiveNumber("--max-position-error", value, error);
      } },
  };
  ToolInput input;
  const auto check = [&]() -> std::string {
    const std::string error = checkWritable("--csv", csv);
    return error.empty() ? checkWritable("--png", png) : error;
  };
  if (const std::optional<int> status = startTool(kTool, kUsage, argc, argv, tool_options, check, input))
  {
    return *status;
  }
  const CommonArgs& common = input.args;
  const RobotFile& config = input.config;
  const BagRun& run = input.run;
  const Validation v = validate(config.params, run.data);
  const double duration = run.data.samples.back().time - run.data.samples.front().time;
  std::printf("validate: %zu samples over %.2f s, path %.3f m, replayed through %s\n", run.data.samples.size(),
              duration, v.path_length, common.config.c_str());
  std::printf("  v     RMS error %.3g m/s (%.2f %% of the peak %.3g m/s)\n", v.rms_v,
              v.peak_v > 0.0 ? 100.0 * v.rms_v / v.peak_v : 0.0, v.peak_v);
  std::printf("  omega RMS error %.3g rad/s (%.2f %% of the peak %.3g rad/s)\n", v.rms_omega,
              v.peak_omega > 0.0 ? 100.0 * v.rms_omega / v.peak_omega : 0.0, v.peak_omega);
  std::printf("  path  largest position error %.4g m (%.2f %% of the path), at the end %.4g m and %.4g rad\n",
              v.max_position_error, v.path_length > 0.0 ? 100.0 * v.max_position_error / v.path_length : 0.0,
              v.final_position_error, v.final_yaw_error);

  if (!csv.empty())
  {
    if (!writeCsv(csv, run.data, v))
    {
      return fail(kTool, kExitBadInput, "--csv '" + csv + "': cannot be written");
    }
    std::printf("wrote %s\n", csv.c_str());
  }
  // Without --csv, the plot's data goes through a file of its own, removed after the plot.
  const ScratchFile scratch(png.empty() || !csv.empty() ? "" : "diffbot_validate");
  const std::string plot_data = csv.empty() ? scratch.path() : csv;
  if (!png.empty() && csv.empty() && (plot_data.empty() || !writeCsv(plot_data, run.data, v)))
  {
    return fail(kTool, kExitBadInput, "cannot write the plot's data to a temporary file");
  }
  if (!png.empty())
  {
    const std::string script = diffbot_msgs::findScript(kPlotScript, ros::package::getPath("diffbot_identification"));
    if (script.empty())
    {
      return fail(kTool, kExitBadInput, std::string("cannot find ") + kPlotScript + " (source the workspace)");
    }
    const int status = diffbot_msgs::runPythonScript(script, { plot_data, png });
    if (status != 0)
    {
      return fail(kTool, kExitBadInput, "the plot script failed (status " + std::to_string(status) + ")");
    }
    std::printf("wrote %s\n", png.c_str());
  }
  if (max_position_error > 0.0 && !(v.max_position_error <= max_position_error))
  {
    return fail(kTool, kExitOverBound, "the predicted path leaves the measured one by " +
                                    std::to_string(v.max_position_error) + " m, more than --max-position-error " +
                                    std::to_string(max_position_error) + " m");
  }
  return 0;
}
