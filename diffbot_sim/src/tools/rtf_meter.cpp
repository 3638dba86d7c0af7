// Measures the real-time factor of a running simulation: simulated seconds of /clock per wall
// second, over a wall-clock window. Run it with use_sim_time false:
//   rtf_meter [window_s] [warmup_s]      prints "rtf_meter: sim 12.3 s in 1.00 s wall: RTF 12.3"

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include <cstdio>
#include <string>

namespace
{
constexpr double kDefaultWindow = 5.0;   ///< measurement window [s, wall]
constexpr double kDefaultWarmup = 1.0;   ///< time after the first /clock before measuring [s, wall]
constexpr double kClockTimeout = 30.0;   ///< wait for the first /clock [s, wall]
constexpr double kPoll = 0.001;          ///< callback wait [s, wall]
}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "rtf_meter", ros::init_options::AnonymousName);
  const double window = argc > 1 ? std::stod(argv[1]) : kDefaultWindow;
  const double warmup = argc > 2 ? std::stod(argv[2]) : kDefaultWarmup;
  ros::NodeHandle nh;
  double clock = -1.0;
  ros::Subscriber sub = nh.subscribe<rosgraph_msgs::Clock>(
      "/clock", 100, [&clock](const rosgraph_msgs::Clock::ConstPtr& msg) { clock = msg->clock.toSec(); });
  const auto spinUntil = [&](const ros::WallTime& until, bool stop_on_clock) {
    while (ros::ok() && ros::WallTime::now() < until && !(stop_on_clock && clock >= 0.0))
    {
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(kPoll));
    }
  };
  spinUntil(ros::WallTime::now() + ros::WallDuration(kClockTimeout), true);
  if (clock < 0.0)
  {
    std::fprintf(stderr, "rtf_meter: no /clock within %.0f s\n", kClockTimeout);
    return 1;
  }
  spinUntil(ros::WallTime::now() + ros::WallDuration(warmup), false);
  const double sim_start = clock;
  const ros::WallTime wall_start = ros::WallTime::now();
  spinUntil(wall_start + ros::WallDuration(window), false);
  const double wall = (ros::WallTime::now() - wall_start).toSec();
  const double sim = clock - sim_start;
  std::printf("rtf_meter: sim %.3f s in %.3f s wall: RTF %.2f\n", sim, wall, sim / wall);
  return sim > 0.0 ? 0 : 1;
}
