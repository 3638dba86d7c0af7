// Round trip of one small roscpp message between two processes (TCP, tcpNoDelay):
//   ping_pong pong           # echoes ping -> pong
//   ping_pong ping [count]   # sends count pings, prints the round-trip statistics
// The lower bound of what a lockstep period between two processes can cost.

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_msgs/Header.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

namespace
{
constexpr int kDefaultCount = 5000;      ///< round trips measured [-]
constexpr int kWarmup = 200;             ///< round trips discarded first [-]
constexpr double kConnectTimeout = 10.0; ///< wait for the peer [s, wall]
constexpr double kReplyTimeout = 1.0;    ///< wait for one reply [s, wall]
constexpr double kMicro = 1e6;           ///< [us/s]

int pong(ros::NodeHandle& nh)
{
  ros::Publisher pub = nh.advertise<std_msgs::Header>("pong", 1);
  ros::Subscriber sub = nh.subscribe<std_msgs::Header>(
      "ping", 1, [&pub](const std_msgs::Header::ConstPtr& msg) { pub.publish(*msg); },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ros::spin();
  return 0;
}

int ping(ros::NodeHandle& nh, int count)
{
  uint32_t received = 0;
  ros::Publisher pub = nh.advertise<std_msgs::Header>("ping", 1);
  ros::Subscriber sub = nh.subscribe<std_msgs::Header>(
      "pong", 1, [&received](const std_msgs::Header::ConstPtr& msg) { received = msg->seq; }, ros::VoidConstPtr(),
      ros::TransportHints().tcpNoDelay());
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(kConnectTimeout);
  while (ros::ok() && (pub.getNumSubscribers() == 0 || sub.getNumPublishers() == 0))
  {
    if (ros::WallTime::now() > deadline)
    {
      std::fprintf(stderr, "ping_pong: no pong peer within %.0f s\n", kConnectTimeout);
      return 1;
    }
    ros::WallDuration(0.01).sleep();
  }
  std::vector<double> samples;
  samples.reserve(count);
  std_msgs::Header msg;
  for (int i = 1; i <= count + kWarmup && ros::ok(); ++i)
  {
    msg.seq = static_cast<uint32_t>(i);
    const ros::WallTime start = ros::WallTime::now();
    pub.publish(msg);
    const ros::WallTime reply_deadline = start + ros::WallDuration(kReplyTimeout);
    while (received != msg.seq)
    {
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.0001));
      if (ros::WallTime::now() > reply_deadline)
      {
        std::fprintf(stderr, "ping_pong: reply %d lost\n", i);
        return 1;
      }
    }
    if (i > kWarmup)
    {
      samples.push_back((ros::WallTime::now() - start).toSec() * kMicro);
    }
  }
  std::sort(samples.begin(), samples.end());
  const auto at = [&samples](double q) { return samples[static_cast<size_t>(q * (samples.size() - 1))]; };
  std::printf("ping_pong: %zu round trips: median %.1f us, p10 %.1f us, p90 %.1f us, p99 %.1f us\n", samples.size(),
              at(0.5), at(0.1), at(0.9), at(0.99));
  return 0;
}
}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "ping_pong", ros::init_options::AnonymousName);
  const std::string mode = argc > 1 ? argv[1] : "";
  ros::NodeHandle nh;
  if (mode == "pong")
  {
    return pong(nh);
  }
  if (mode == "ping")
  {
    return ping(nh, argc > 2 ? std::max(1, std::stoi(argv[2])) : kDefaultCount);
  }
  std::fprintf(stderr, "usage: ping_pong ping [count] | ping_pong pong\n");
  return 2;
}
