#pragma once

// Waiting on a condition with a deadline, never sleep-and-hope: waitFor() spins the global callback
// queue from the test thread; Monitor serves tests whose callbacks run on an AsyncSpinner.

#include <ros/ros.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>

namespace diffbot_testing
{

/// Wall-clock deadline used by default for conditions that depend on nodes starting [s].
constexpr double kStartupTimeout = 30.0;
/// Period at which waitFor() polls callbacks and the condition by default [s, wall].
constexpr double kPollPeriod = 0.002;

/**
 * \brief Spins the global callback queue until the condition holds or the wall-clock deadline passes.
 * \param condition predicate evaluated after each spin
 * \param timeout wall-clock deadline [s]
 * \param poll pause between two spins [s, wall]
 * \return true when the condition held before the deadline
 */
inline bool waitFor(const std::function<bool()>& condition, double timeout, double poll = kPollPeriod)
{
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok())
  {
    ros::spinOnce();
    if (condition())
    {
      return true;
    }
    if (ros::WallTime::now() > deadline)
    {
      return false;
    }
    ros::WallDuration(poll).sleep();
  }
  return false;
}

/**
 * \brief Spins until the ROS clock has advanced by the given duration (or a wall deadline).
 * \param duration ROS time to wait [s]
 * \param wall_timeout wall-clock deadline [s]
 * \return true when ROS time advanced by duration
 */
inline bool waitForSimTime(double duration, double wall_timeout)
{
  const ros::Time start = ros::Time::now();
  return waitFor([&] { return (ros::Time::now() - start).toSec() >= duration; }, wall_timeout);
}

/**
 * \brief A mutex and a condition variable for state written by callbacks on spinner threads and read
 *        by the test thread: callbacks change the state under lock() and call notify(); the test waits
 *        with waitFor(), its condition evaluated under the lock.
 */
class Monitor
{
public:
  /// \brief The lock under which the shared state is read and written.
  std::unique_lock<std::mutex> lock() { return std::unique_lock<std::mutex>(mutex_); }

  /// \brief Wakes waitFor() to evaluate its condition again (call after changing the state).
  void notify() { changed_.notify_all(); }

  /**
   * \brief Waits until the condition (evaluated under the lock) holds or the deadline passes.
   * \param condition predicate over the shared state
   * \param timeout wall-clock deadline [s]
   * \param poll longest pause between two evaluations without a notify() [s, wall]
   * \return true when the condition held before the deadline
   */
  bool waitFor(const std::function<bool()>& condition, double timeout, double poll = kPollPeriod)
  {
    using Clock = std::chrono::steady_clock;
    const auto deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
    const auto pause = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(poll));
    std::unique_lock<std::mutex> held(mutex_);
    while (!condition())
    {
      const auto now = Clock::now();
      if (now >= deadline)
      {
        return false;
      }
      changed_.wait_until(held, std::min(deadline, now + pause));
    }
    return true;
  }

private:
  std::mutex mutex_;
  std::condition_variable changed_;
};

}  // namespace diffbot_testing
