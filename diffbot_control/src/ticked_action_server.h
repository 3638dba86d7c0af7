#pragma once

#include <actionlib/server/action_server.h>
#include <actionlib_msgs/GoalStatusArray.h>
#include <diffbot_msgs/subscriber_count.h>
#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <string>

namespace diffbot_control
{

/// actionlib's rate of the status topic when no parameter sets it [Hz].
constexpr double kActionlibDefaultStatusRate = 5.0;
/// actionlib's parameter of that rate, searched up the tree from the action's namespace.
constexpr char kStatusRateKey[] = "actionlib_status_frequency";
/// actionlib's older, deprecated name of it, read first in the action's own namespace.
constexpr char kDeprecatedStatusRateKey[] = "status_frequency";
/// Queue of the status publication [messages]: actionlib's advertisement (the first) sets it.
constexpr uint32_t kStatusQueue = 50;

/**
 * \brief An actionlib::ActionServer whose status topic is published from the controller's ticks
 *        instead of a ROS-time timer of its own, at the same rate (`actionlib_status_frequency`,
 *        found as actionlib finds it; default 5 Hz) and with the same messages.
 *
 * roscpp keeps a process's ROS-time timers in one list, and every firing re-sorts it with a linear
 * search per comparison: a fleet of 100 controllers serving two actions each had 200 such timers,
 * and their 1000 firings per simulated second were the fleet's largest cost in lockstep. The owner
 * calls publishStatusAt() at every control tick; the status goes out on the first tick at or after
 * each 1 / rate. Where the deprecated `status_frequency` is set in the action's namespace,
 * actionlib's own timer is left to publish, as it would.
 *
 * A status due while nobody subscribes to it is left out (actionlib latches the topic, so each
 * publish costs a serialisation even for nobody; a fleet of 100 has 200 status topics): a new
 * subscriber gets the last status published as latched, and the next one at the next due tick,
 * within 1 / rate.
 */
template <class Action>
class TickedActionServer : public actionlib::ActionServer<Action>
{
public:
  using Base = actionlib::ActionServer<Action>;

  /// \brief As actionlib::ActionServer's constructor with auto_start false; start() starts it.
  TickedActionServer(const ros::NodeHandle& nh, const std::string& name,
                     boost::function<void(typename Base::GoalHandle)> goal_cb,
                     boost::function<void(typename Base::GoalHandle)> cancel_cb)
    : Base(nh, name, goal_cb, cancel_cb, false), action_nh_(nh, name)
  {
  }

  /**
   * \brief Starts the server (actionlib's start()), with actionlib's status timer left out when
   *        this class publishes the status: the rate key reads 0 in the action's namespace while
   *        actionlib reads it, and is restored (or removed) at once.
   */
  void start()
  {
    if (action_nh_.hasParam(kDeprecatedStatusRateKey))
    {
      Base::start();  // actionlib's timer publishes, as it would
      return;
    }
    double rate = kActionlibDefaultStatusRate;
    std::string key;
    if (action_nh_.searchParam(kStatusRateKey, key))
    {
      action_nh_.param(key, rate, kActionlibDefaultStatusRate);
    }
    if (!(rate > 0.0))
    {
      Base::start();  // no status timer either way
      return;
    }
    XmlRpc::XmlRpcValue local;
    const bool had_local = action_nh_.getParam(kStatusRateKey, local);
    action_nh_.setParam(kStatusRateKey, 0.0);
    Base::start();
    if (had_local)
    {
      action_nh_.setParam(kStatusRateKey, local);
    }
    else
    {
      action_nh_.deleteParam(kStatusRateKey);
    }
    status_period_ = ros::Duration(1.0 / rate);
    // The same publication as actionlib's (one per topic in a process), with callbacks that count
    // its subscribers: the status is latched, so each publish serialises it even for nobody.
    status_watch_ = action_nh_.advertise<actionlib_msgs::GoalStatusArray>(
        "status", kStatusQueue, listeners_.onConnect(), listeners_.onDisconnect(), ros::VoidConstPtr(), true);
  }

  /**
   * \brief At a control tick: publishes the status when 1 / rate has passed since it was last
   *        published (at once on the first tick, and after the clock has jumped back).
   * \param now the tick [ROS time]
   */
  void publishStatusAt(const ros::Time& now)
  {
    if (status_period_.isZero())
    {
      return;
    }
    if (now < last_status_)
    {
      last_status_ = ros::Time();  // the clock jumped back: a new timeline
    }
    if (last_status_.isZero() || now >= last_status_ + status_period_)
    {
      last_status_ = now;  // due: published only to a listener, at actionlib's cadence either way
      if (listeners_.any())
      {
        publishStatus();
      }
    }
  }

private:
  // Protected in ActionServerBase, private in ActionServer: named through the base, called virtually.
  using actionlib::ActionServerBase<Action>::publishStatus;

  ros::NodeHandle action_nh_;  ///< the action's namespace, where actionlib reads its keys
  ros::Duration status_period_;  ///< 1 / rate while this class publishes the status, else zero [s]
  ros::Time last_status_;        ///< the tick the status was last due at [ROS time]
  diffbot_msgs::SubscriberCount listeners_;  ///< subscribers of the status topic
  ros::Publisher status_watch_;              ///< the status publication, with listeners_'s callbacks
};

}  // namespace diffbot_control
