// The simulator as a drop-in base (what TurtleBot3 or robot_localization setups expect):
//  - sim_drop_in.test: the simulator and robot_state_publisher (sim_under_test.launch) with base_frame:=base_footprint and a start pose x, y, yaw:
//    odometry's child frame is base_footprint, the TF tree odom -> base_footprint -> base_link is
//    whole (the robot model's root follows the frame), the robot starts and resets to the start
//    pose, the covariances have their defaults, rviz's 2D Pose Estimate (initialpose) teleports the
//    robot and a non-finite, tilted or foreign-frame one is refused.
//  - sim_drop_in_no_tf.test: the simulator alone with publish_tf:=false, other wheel joint names and other
//    covariances: no TF at all, the joint names and covariances as configured.
// Each .test runs its case (--gtest_filter). Private parameters: ~base_frame, ~x, ~y, ~yaw [m, m, rad] (the
// start pose the launch gave), ~left_joint, ~right_joint, ~pose_covariance_diagonal,
// ~twist_covariance_diagonal (the expected values).

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_srvs/Empty.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/utils.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "diffbot_testing/goals.h"
#include "diffbot_testing/latest.h"
#include "diffbot_testing/main.h"
#include "diffbot_testing/odometry.h"
#include "diffbot_testing/wait.h"

namespace
{
using diffbot_testing::Latest;
using diffbot_testing::poseEstimate;
using diffbot_testing::waitFor;
using diffbot_testing::yawOf;

constexpr double kWallTimeout = 30.0;     ///< deadline of each condition [s, wall]
constexpr double kPoseTolerance = 1e-6;   ///< a teleported or reset pose is exact [m, rad]
constexpr double kRestSpeed = 1e-6;       ///< at rest after a teleport [m/s, rad/s]
constexpr double kCovarianceTolerance = 1e-12;  ///< relative [-]
/// Odometry messages that must arrive without a single TF message when publish_tf is false [-].
constexpr size_t kOdomWithoutTf = 100;
constexpr int kCovarianceSide = 6;        ///< nav_msgs/Odometry's 6x6 covariance matrices [-]


class SimDropIn : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ros::NodeHandle private_nh("~");
    private_nh.param<std::string>("base_frame", base_frame_, "base_link");
    private_nh.param("x", x0_, 0.0);
    private_nh.param("y", y0_, 0.0);
    private_nh.param("yaw", yaw0_, 0.0);
    private_nh.param<std::string>("left_joint", left_joint_, "left_wheel_joint");
    private_nh.param<std::string>("right_joint", right_joint_, "right_wheel_joint");
    ASSERT_TRUE(private_nh.getParam("pose_covariance_diagonal", pose_covariance_));
    ASSERT_TRUE(private_nh.getParam("twist_covariance_diagonal", twist_covariance_));
    ASSERT_EQ(pose_covariance_.size(), static_cast<size_t>(kCovarianceSide));
    ASSERT_EQ(twist_covariance_.size(), static_cast<size_t>(kCovarianceSide));
    pose_pub_ = nh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("initialpose", 10);
    ASSERT_TRUE(odom_.waitForCount(1, kWallTimeout)) << "no odom";
    ASSERT_TRUE(waitFor([&] { return pose_pub_.getNumSubscribers() > 0; }, kWallTimeout)) << "nobody on initialpose";
  }

  /// True when the latest odometry shows (x, y, yaw) at rest.
  bool at(double x, double y, double yaw) const
  {
    const auto odom = odom_.get();
    return odom && diffbot_testing::atRestAt(*odom, x, y, yaw, kPoseTolerance, kRestSpeed);
  }

  /// Publishes a pose estimate and waits for odometry of count() + margin: true when it was refused.
  bool refused(const geometry_msgs::PoseWithCovarianceStamped& msg)
  {
    const auto before = odom_.get()->pose.pose;
    pose_pub_.publish(msg);
    const size_t count = odom_.count();
    // The estimate is served before the next periods' odometry; a few periods later it shows.
    EXPECT_TRUE(odom_.waitForCount(count + 5, kWallTimeout));
    const auto after = odom_.get()->pose.pose;
    return after.position.x == before.position.x && after.position.y == before.position.y &&
           after.orientation.z == before.orientation.z && after.orientation.w == before.orientation.w;
  }

  void expectCovariances(const nav_msgs::Odometry& odom) const
  {
    for (int i = 0; i < kCovarianceSide; ++i)
    {
      const int diagonal = i * (kCovarianceSide + 1);
      EXPECT_NEAR(odom.pose.covariance[diagonal], pose_covariance_[i], kCovarianceTolerance * pose_covariance_[i])
          << "pose covariance " << i;
      EXPECT_NEAR(odom.twist.covariance[diagonal], twist_covariance_[i], kCovarianceTolerance * twist_covariance_[i])
          << "twist covariance " << i;
    }
  }

  ros::NodeHandle nh_;
  Latest<nav_msgs::Odometry> odom_{ nh_, "odom" };
  Latest<sensor_msgs::JointState> joints_{ nh_, "joint_states" };
  Latest<tf2_msgs::TFMessage> tf_{ nh_, "tf" };
  ros::Publisher pose_pub_;
  std::string base_frame_;
  std::string left_joint_;
  std::string right_joint_;
  double x0_ = 0.0;    // [m]
  double y0_ = 0.0;    // [m]
  double yaw0_ = 0.0;  // [rad]
  std::vector<double> pose_covariance_;
  std::vector<double> twist_covariance_;
};

TEST_F(SimDropIn, BaseFootprintStartPoseAndPoseEstimates)
{
  // Frames and start pose.
  EXPECT_EQ(odom_.get()->child_frame_id, base_frame_);
  EXPECT_TRUE(at(x0_, y0_, yaw0_)) << "the robot does not start at (" << x0_ << ", " << y0_ << ", " << yaw0_ << ")";
  expectCovariances(*odom_.get());

  // One TF tree: odom -> base_footprint (the simulator) -> base_link (the robot model's fixed root joint).
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer, nh_);
  std::string error;
  ASSERT_TRUE(waitFor([&] { return buffer.canTransform("odom", "left_wheel_link", ros::Time(0), &error); }, kWallTimeout))
      << "no TF from odom to the wheels: " << error;
  const auto base = buffer.lookupTransform("odom", "base_link", ros::Time(0));
  EXPECT_NEAR(base.transform.translation.x, x0_, kPoseTolerance);
  EXPECT_NEAR(base.transform.translation.y, y0_, kPoseTolerance);
  EXPECT_NEAR(tf2::getYaw(base.transform.rotation), yaw0_, kPoseTolerance);

  // 2D Pose Estimate teleports, at rest.
  constexpr double kX = 1.0;
  constexpr double kY = 2.0;
  constexpr double kYaw = -0.5;
  pose_pub_.publish(poseEstimate(kX, kY, kYaw));
  EXPECT_TRUE(waitFor([&] { return at(kX, kY, kYaw); }, kWallTimeout)) << "initialpose did not teleport the robot";

  // Refused: non-finite, tilted, another frame, a quaternion of the wrong length.
  auto nan_pose = poseEstimate(3.0, 3.0, 0.0);
  nan_pose.pose.pose.position.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(refused(nan_pose)) << "a NaN pose estimate moved the robot";
  auto tilted = poseEstimate(3.0, 3.0, 0.0);
  tf2::Quaternion q;
  q.setRPY(0.3, 0.0, 0.0);
  tilted.pose.pose.orientation.x = q.x();
  tilted.pose.pose.orientation.w = q.w();
  EXPECT_TRUE(refused(tilted)) << "a tilted pose estimate moved the robot";
  EXPECT_TRUE(refused(poseEstimate(3.0, 3.0, 0.0, "map"))) << "a pose estimate in another frame moved the robot";
  auto long_quaternion = poseEstimate(3.0, 3.0, 0.0);
  long_quaternion.pose.pose.orientation.w = 2.0;
  EXPECT_TRUE(refused(long_quaternion)) << "a quaternion of length 2 moved the robot";
  EXPECT_TRUE(at(kX, kY, kYaw));

  // reset goes back to the start pose, not to the origin.
  ros::ServiceClient reset = nh_.serviceClient<std_srvs::Empty>("reset");
  ASSERT_TRUE(reset.waitForExistence(ros::Duration(kWallTimeout)));
  std_srvs::Empty srv;
  ASSERT_TRUE(reset.call(srv));
  EXPECT_TRUE(waitFor([&] { return at(x0_, y0_, yaw0_); }, kWallTimeout)) << "reset did not return to the start pose";
}

TEST_F(SimDropIn, NoTfJointNamesAndCovariancesAsConfigured)
{
  ASSERT_TRUE(joints_.waitForCount(1, kWallTimeout));
  const auto joints = joints_.get();
  ASSERT_EQ(joints->name.size(), 2u);
  EXPECT_EQ(joints->name[0], left_joint_);
  EXPECT_EQ(joints->name[1], right_joint_);
  expectCovariances(*odom_.get());
  // Odometry flows, TF never comes (and the simulator does not even advertise it).
  const size_t start = odom_.count();
  ASSERT_TRUE(odom_.waitForCount(start + kOdomWithoutTf, kWallTimeout));
  EXPECT_EQ(tf_.count(), 0u) << "TF published with publish_tf false";
  EXPECT_EQ(tf_.publishers(), 0u) << "somebody publishes tf";
}

}  // namespace

DIFFBOT_ROSTEST_MAIN("sim_drop_in_test")
