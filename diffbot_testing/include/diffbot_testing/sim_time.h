#pragma once

// Simulated time kept in integer nanoseconds, as a test that is the clock counts it.

#include <ros/time.h>

#include <cmath>
#include <cstdint>

namespace diffbot_testing
{

/// Nanoseconds per second [ns/s].
constexpr int64_t kNsPerSecond = 1000000000;

/// \brief A ros::Time of integer nanoseconds [ns].
inline ros::Time timeFromNs(int64_t ns)
{
  ros::Time t;
  t.fromNSec(static_cast<uint64_t>(ns));
  return t;
}

/// \brief Seconds [s] as the nearest integer nanoseconds [ns].
inline int64_t nsFromSeconds(double seconds)
{
  return std::llround(seconds * static_cast<double>(kNsPerSecond));
}

}  // namespace diffbot_testing
