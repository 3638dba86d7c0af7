// diffbot_msgs::LatchedPublisher (rostest, one process): what a subscriber that connects late gets
// from the latch the simulator's odometry and the controller's wheel_cmd use in lockstep.

#include <diffbot_msgs/latched_publisher.h>
#include <gtest/gtest.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_msgs/Header.h>

#include <boost/make_shared.hpp>
#include <functional>
#include <string>
#include <vector>

namespace
{

constexpr double kDeadline = 10.0;   ///< longest wait for a condition [s, wall]
constexpr double kServeWait = 0.01;  ///< one wait on the subscriber's queue [s, wall]
constexpr uint32_t kQueue = 10;      ///< publisher and subscriber queues [messages]

/// A publisher and a subscriber on their own callback queues, served by the test's thread only.
class LatchedPublisherTest : public ::testing::Test
{
protected:
  LatchedPublisherTest()
  {
    pub_nh_.setCallbackQueue(&pub_queue_);
    sub_nh_.setCallbackQueue(&sub_queue_);
  }

  /// A message told apart by its frame.
  static std_msgs::Header::Ptr message(int i)
  {
    auto msg = boost::make_shared<std_msgs::Header>();
    msg->frame_id = "message_" + std::to_string(i);
    msg->stamp = ros::Time(i, 0);
    return msg;
  }

  void subscribe(const std::string& topic)
  {
    sub_ = sub_nh_.subscribe<std_msgs::Header>(topic, kQueue, [this](const std_msgs::Header::ConstPtr& msg) {
      received_.push_back(msg->frame_id + " at " + std::to_string(msg->stamp.sec));
    });
  }

  /// Serves both queues until `done` holds; false at the deadline.
  bool serveUntil(const std::function<bool()>& done)
  {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(kDeadline);
    while (!done())
    {
      if (ros::WallTime::now() > deadline)
      {
        return false;
      }
      pub_queue_.callAvailable();
      sub_queue_.callAvailable(ros::WallDuration(kServeWait));
    }
    return true;
  }

  ros::CallbackQueue pub_queue_;
  ros::CallbackQueue sub_queue_;
  ros::NodeHandle pub_nh_{ "~" };
  ros::NodeHandle sub_nh_{ "~" };
  ros::Subscriber sub_;
  std::vector<std::string> received_;
};

TEST_F(LatchedPublisherTest, ALateSubscriberGetsTheLastMessageOnceThenTheNextOnes)
{
  diffbot_msgs::LatchedPublisher<std_msgs::Header> pub;
  pub.advertise(pub_nh_, "latched", kQueue, true);
  pub.publish(message(1));
  pub.publish(message(2));  // nobody listens yet: kept
  subscribe("latched");
  ASSERT_TRUE(serveUntil([&] { return !received_.empty(); })) << "the latched message never came";
  pub.publish(message(3));
  ASSERT_TRUE(serveUntil([&] { return received_.size() >= 2; })) << "the message after the latched one never came";
  EXPECT_EQ(received_, (std::vector<std::string>{ "message_2 at 2", "message_3 at 3" }));
}

TEST_F(LatchedPublisherTest, ASecondSubscriberInTheSameProcessSharesTheConnectionAndGetsWhatFollows)
{
  // roscpp gives the subscribers of one topic in one process one connection: the latch answers a
  // connection, so the second subscriber gets no latched message, only what is published after it.
  diffbot_msgs::LatchedPublisher<std_msgs::Header> pub;
  pub.advertise(pub_nh_, "latched_shared", kQueue, true);
  pub.publish(message(7));
  subscribe("latched_shared");
  ASSERT_TRUE(serveUntil([&] { return received_.size() == 1; }));
  std::vector<std::string> second;
  ros::Subscriber other = sub_nh_.subscribe<std_msgs::Header>(
      "latched_shared", kQueue, [&second](const std_msgs::Header::ConstPtr& msg) { second.push_back(msg->frame_id); });
  pub.publish(message(8));
  ASSERT_TRUE(serveUntil([&] { return received_.size() == 2 && !second.empty(); }));
  EXPECT_EQ(received_, (std::vector<std::string>{ "message_7 at 7", "message_8 at 8" }));
  EXPECT_EQ(second, (std::vector<std::string>{ "message_8" }));
}

TEST_F(LatchedPublisherTest, WithoutLatchALateSubscriberGetsOnlyWhatFollows)
{
  diffbot_msgs::LatchedPublisher<std_msgs::Header> pub;
  pub.advertise(pub_nh_, "plain", kQueue, false);
  pub.publish(message(1));
  subscribe("plain");
  ASSERT_TRUE(serveUntil([&] { return pub.publisher().getNumSubscribers() > 0; }));
  pub.publish(message(2));
  ASSERT_TRUE(serveUntil([&] { return !received_.empty(); })) << "the message published after the connection never came";
  EXPECT_EQ(received_, (std::vector<std::string>{ "message_2 at 2" }));
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_latched_publisher");
  ros::NodeHandle keep_alive;  // the node stays up between the tests
  return RUN_ALL_TESTS();
}
