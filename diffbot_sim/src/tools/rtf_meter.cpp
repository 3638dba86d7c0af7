// Measures the real-time factor of a running simulation: simulated seconds of /clock per wall
// second, over a wall-clock window (it runs on wall time whatever /use_sim_time says):
//   rtf_meter [window_s] [warmup_s] [--continuous]
//     prints "rtf_meter: sim 12.3 s in 1.00 s wall: RTF 12.3"
//
// By default it reads two samples of /clock, window_s apart: it subscribes, takes the first
// message (a lockstep simulator's /clock is latched, a paced one's comes within a period) with its
// wall time of arrival, and unsubscribes. Between the samples it is no subscriber, so the
// measurement does not load what it measures: every /clock message to a subscriber in another
// process costs the simulator's process a serialisation, a socket write and a wake-up of its
// sending thread, at full lockstep speed a third of a core. Between them it sleeps (a thread
// polling its queue would take a share of the cores it measures). --continuous stays subscribed
// through the window instead (the cost of, say, an rviz on /clock).

#include <diffbot_msgs/wall_time_args.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

namespace
{
constexpr double kDefaultWindow = 5.0;   ///< measurement window [s, wall]
constexpr double kDefaultWarmup = 1.0;   ///< time after the first /clock before measuring [s, wall]
constexpr double kClockTimeout = 30.0;   ///< wait for the first /clock [s, wall]
constexpr double kPoll = 0.001;          ///< callback wait [s, wall]
constexpr double kSleepSlice = 0.1;      ///< longest sleep between samples, for a prompt Ctrl-C [s, wall]
constexpr uint32_t kQueue = 100;         ///< subscriber queue [messages]
/// What /use_sim_time is remapped to: a key nobody sets, so roscpp runs this node on wall time.
constexpr const char* kWallTimeKey = "/rtf_meter_runs_on_wall_time";

/// A /clock reading: the simulated time and the wall time it arrived at.
struct Sample
{
  double sim = 0.0;  ///< [s, sim]
  ros::WallTime wall;
};

/// Serves the callbacks until `until` or, with `done`, until it returns true.
template <typename Done>
void spinUntil(const ros::WallTime& until, Done done)
{
  while (ros::ok() && ros::WallTime::now() < until && !done())
  {
    ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(kPoll));
  }
}

/// Sleeps until `until` [wall]: between its samples the meter has nothing to serve, and a thread
/// polling its queue would take its share of the cores it measures.
void sleepUntil(const ros::WallTime& until)
{
  for (ros::WallTime now = ros::WallTime::now(); ros::ok() && now < until; now = ros::WallTime::now())
  {
    ros::WallDuration(std::min(kSleepSlice, (until - now).toSec())).sleep();
  }
}

/// Subscribes to /clock, takes one message, unsubscribes; none within `timeout` [s, wall].
std::optional<Sample> sampleClock(ros::NodeHandle& nh, double timeout)
{
  std::optional<Sample> sample;
  ros::Subscriber sub = nh.subscribe<rosgraph_msgs::Clock>(
      "/clock", kQueue, [&sample](const rosgraph_msgs::Clock::ConstPtr& msg) {
        if (!sample)
        {
          sample = Sample{ msg->clock.toSec(), ros::WallTime::now() };
        }
      });
  spinUntil(ros::WallTime::now() + ros::WallDuration(timeout), [&sample] { return sample.has_value(); });
  return sample;
}
}  // namespace

int main(int argc, char** argv)
{
  // Wall time whatever /use_sim_time says (the launch files set it true).
  diffbot_msgs::WallTimeArgs args(argc, argv, kWallTimeKey);
  ros::init(args.argc(), args.argv(), "rtf_meter", ros::init_options::AnonymousName);
  bool continuous = false;
  std::vector<double> numbers;
  for (int i = 1; i < args.argc(); ++i)
  {
    if (std::strcmp(args.argv()[i], "--continuous") == 0)
    {
      continuous = true;
    }
    else
    {
      numbers.push_back(std::stod(args.argv()[i]));
    }
  }
  const double window = numbers.size() > 0 ? numbers[0] : kDefaultWindow;
  const double warmup = numbers.size() > 1 ? numbers[1] : kDefaultWarmup;
  ros::NodeHandle nh;
  const std::optional<Sample> first = sampleClock(nh, kClockTimeout);
  if (!first)
  {
    std::fprintf(stderr, "rtf_meter: no /clock within %.0f s\n", kClockTimeout);
    return 1;
  }
  std::optional<Sample> start;
  std::optional<Sample> end;
  if (continuous)
  {
    Sample latest = *first;
    ros::Subscriber sub = nh.subscribe<rosgraph_msgs::Clock>(
        "/clock", kQueue,
        [&latest](const rosgraph_msgs::Clock::ConstPtr& msg) { latest = Sample{ msg->clock.toSec(), ros::WallTime::now() }; });
    spinUntil(ros::WallTime::now() + ros::WallDuration(warmup), [] { return false; });
    start = latest;
    spinUntil(start->wall + ros::WallDuration(window), [] { return false; });
    end = latest;
  }
  else
  {
    sleepUntil(ros::WallTime::now() + ros::WallDuration(warmup));
    start = sampleClock(nh, kClockTimeout);
    sleepUntil(start ? start->wall + ros::WallDuration(window) : ros::WallTime::now());
    end = start ? sampleClock(nh, kClockTimeout) : std::nullopt;
  }
  if (!start || !end)
  {
    std::fprintf(stderr, "rtf_meter: /clock stopped\n");
    return 1;
  }
  const double wall = (end->wall - start->wall).toSec();
  const double sim = end->sim - start->sim;
  std::printf("rtf_meter: sim %.3f s in %.3f s wall: RTF %.2f\n", sim, wall, sim / wall);
  return sim > 0.0 ? 0 : 1;
}
