#include "diffbot_control/progress_monitor.h"

#include "diffbot_control/controller_core.h"

namespace diffbot_control
{

bool ProgressMonitor::observe(double value, int64_t now_ns)
{
  if (!started_ || value < (1.0 - kProgressFraction) * lowest_)
  {
    started_ = true;
    lowest_ = value;
    progress_ns_ = now_ns;
  }
  since_progress_ = nsToSeconds(now_ns - progress_ns_);
  return since_progress_ <= patience_;
}

}  // namespace diffbot_control
