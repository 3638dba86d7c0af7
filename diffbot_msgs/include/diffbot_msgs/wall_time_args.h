#pragma once

// A command line for ros::init with /use_sim_time remapped to a key nobody sets: roscpp then starts
// on wall time whatever the launch files set, and does not subscribe the process to /clock (every
// message of it, all the time). The measuring tools and path_publisher (which takes its time from
// the odometry's stamps) run on wall time so; diffbot_sim_node then puts roscpp on simulated time
// itself (diffbot_sim/src/own_clock.h).

#include <string>
#include <vector>

namespace diffbot_msgs
{

/// \brief argv plus the remap; `argc` and `argv` are what ros::init takes (and leaves its arguments out of).
class WallTimeArgs
{
public:
  /**
   * \param argc, argv the process's command line (outlives this object)
   * \param key the parameter /use_sim_time is remapped to (nobody sets it)
   * \param on false: the command line as it is (sim time as /use_sim_time says)
   */
  WallTimeArgs(int argc, char** argv, const std::string& key, bool on = true)
    : remap_("/use_sim_time:=" + key), args_(argv, argv + argc)
  {
    if (on)
    {
      args_.push_back(remap_.data());
    }
    argc_ = static_cast<int>(args_.size());
  }
  WallTimeArgs(const WallTimeArgs&) = delete;
  WallTimeArgs& operator=(const WallTimeArgs&) = delete;

  int& argc() { return argc_; }
  char** argv() { return args_.data(); }

private:
  std::string remap_;        ///< the remap argument; args_ points into it
  std::vector<char*> args_;
  int argc_ = 0;
};

}  // namespace diffbot_msgs
