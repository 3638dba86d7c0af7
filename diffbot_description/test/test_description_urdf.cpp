// Consistency of the robot description (urdf/diffbot.urdf) with the one source of truth of the
// physical parameters (config/diffbot.yaml). The URDF is plain XML (no xacro on Debian), so its
// numbers are copies of the YAML's: this test fails as soon as the two disagree.
//
// Offline gtest (no ROS master). The two files are found by path: the defaults are compiled in
// from the source tree; the environment variables DIFFBOT_URDF and DIFFBOT_YAML override them
// (used to check that the test fails on an edited copy).

#include <gtest/gtest.h>
#include <urdf/model.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <set>
#include <string>

namespace
{

/// Tolerance on lengths copied from the YAML into the URDF [m].
constexpr double kLengthTolerance = 1e-9;
/// Relative tolerance on masses and inertias copied from the YAML [-].
constexpr double kRelativeTolerance = 1e-6;
/// Tolerance on the components of unit axis vectors [-].
constexpr double kAxisTolerance = 1e-9;

/// Name of the root link: the child frame of odometry, on the ground under the axle midpoint P.
const char* const kBaseLink = "base_link";
/// Name of the link carrying the chassis inertia (fixed to base_link: KDL rejects an inertial root).
const char* const kChassisLink = "chassis_link";

std::string pathFromEnv(const char* variable, const char* fallback)
{
  const char* value = std::getenv(variable);
  return (value != nullptr && *value != '\0') ? std::string(value) : std::string(fallback);
}

/// One driving wheel: the names the simulator's joint_states and robot_state_publisher rely on.
struct WheelSpec
{
  std::string joint;
  std::string link;
  double side;  ///< +1 for the left wheel (at +y, REP 103), -1 for the right one
};

const WheelSpec kWheels[] = {
  { "left_wheel_joint", "left_wheel_link", +1.0 },
  { "right_wheel_joint", "right_wheel_link", -1.0 },
};

class DescriptionTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    urdf_path_ = pathFromEnv("DIFFBOT_URDF", DIFFBOT_URDF_PATH);
    yaml_path_ = pathFromEnv("DIFFBOT_YAML", DIFFBOT_YAML_PATH);
    ASSERT_TRUE(model_.initFile(urdf_path_)) << "cannot parse URDF " << urdf_path_;
    ASSERT_NO_THROW(params_ = YAML::LoadFile(yaml_path_)) << "cannot parse YAML " << yaml_path_;
  }

  /// Reads a positive number from the YAML; records a failure (and returns NaN) when it is missing.
  double param(const std::string& key) const
  {
    const YAML::Node node = params_[key];
    if (!node || !node.IsScalar())
    {
      ADD_FAILURE() << "key '" << key << "' missing in " << yaml_path_;
      return std::nan("");
    }
    return node.as<double>();
  }

  /// The wheel joint, checked to exist.
  urdf::JointConstSharedPtr joint(const std::string& name) const
  {
    urdf::JointConstSharedPtr j = model_.getJoint(name);
    EXPECT_TRUE(j != nullptr) << "joint '" << name << "' missing in " << urdf_path_;
    return j;
  }

  std::string urdf_path_;
  std::string yaml_path_;
  urdf::Model model_;
  YAML::Node params_;
};

::testing::AssertionResult near(double actual, double expected, double tolerance)
{
  if (std::fabs(actual - expected) <= tolerance)
  {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "URDF has " << actual << ", expected " << expected
                                       << " (difference " << actual - expected << ")";
}

::testing::AssertionResult relativelyNear(double actual, double expected)
{
  return near(actual, expected, kRelativeTolerance * std::fabs(expected));
}

/// Unit vector along the cylinder's axis (its local z) in the frame of the link owning the shape.
urdf::Vector3 cylinderAxis(const urdf::Pose& origin)
{
  return origin.rotation * urdf::Vector3(0.0, 0.0, 1.0);
}

TEST_F(DescriptionTest, RootIsBaseLink)
{
  ASSERT_TRUE(model_.getRoot() != nullptr);
  EXPECT_EQ(model_.getRoot()->name, kBaseLink);
}

/// The description diffbot.launch loads (scripts/diffbot_description.py) for a ~base_frame.
std::string describedFor(const std::string& base_frame)
{
  const std::string command = std::string(DIFFBOT_DESCRIPTION_SCRIPT) + " --base-frame " + base_frame;
  std::string text;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr)
  {
    return text;
  }
  char buffer[4096];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0)
  {
    text.append(buffer, n);
  }
  return ::pclose(pipe) == 0 ? text : std::string();
}

TEST(DescriptionForBaseFrame, BaseLinkIsTheFileAsItIs)
{
  urdf::Model model;
  ASSERT_TRUE(model.initString(describedFor(kBaseLink)));
  ASSERT_TRUE(model.getRoot() != nullptr);
  EXPECT_EQ(model.getRoot()->name, kBaseLink);
}

TEST(DescriptionForBaseFrame, BaseFootprintIsTheRootAboveBaseLink)
{
  // REP 120: odom -> base_footprint (the simulator's TF with ~base_frame base_footprint) ->
  // base_link by a fixed joint; base_link already lies on the ground, so the joint is the identity.
  urdf::Model model;
  ASSERT_TRUE(model.initString(describedFor("base_footprint")));
  ASSERT_TRUE(model.getRoot() != nullptr);
  EXPECT_EQ(model.getRoot()->name, "base_footprint");
  const urdf::LinkConstSharedPtr base = model.getLink(kBaseLink);
  ASSERT_TRUE(base != nullptr);
  ASSERT_TRUE(base->parent_joint != nullptr);
  EXPECT_EQ(base->parent_joint->type, urdf::Joint::FIXED);
  EXPECT_EQ(base->parent_joint->parent_link_name, "base_footprint");
  const urdf::Pose& origin = base->parent_joint->parent_to_joint_origin_transform;
  EXPECT_NEAR(origin.position.x, 0.0, kLengthTolerance);
  EXPECT_NEAR(origin.position.y, 0.0, kLengthTolerance);
  EXPECT_NEAR(origin.position.z, 0.0, kLengthTolerance);
  EXPECT_NEAR(origin.rotation.w, 1.0, kAxisTolerance);
  // The rest of the tree is the file's: the wheels still hang off base_link.
  for (const WheelSpec& wheel : kWheels)
  {
    const urdf::JointConstSharedPtr joint = model.getJoint(wheel.joint);
    ASSERT_TRUE(joint != nullptr) << wheel.joint;
    EXPECT_EQ(joint->parent_link_name, kBaseLink);
  }
}

TEST_F(DescriptionTest, WheelJointsAreContinuousAboutPlusY)
{
  for (const WheelSpec& wheel : kWheels)
  {
    SCOPED_TRACE(wheel.joint);
    urdf::JointConstSharedPtr j = joint(wheel.joint);
    ASSERT_TRUE(j != nullptr);
    EXPECT_EQ(j->type, urdf::Joint::CONTINUOUS) << "wheel joints must be continuous";
    EXPECT_EQ(j->parent_link_name, kBaseLink);
    EXPECT_EQ(j->child_link_name, wheel.link);
    // The axis expressed in base_link: +y for both wheels, so that a positive wheel angle
    // (and a positive WheelVelocities value) moves the robot forward.
    const urdf::Vector3 axis = j->parent_to_joint_origin_transform.rotation * j->axis;
    EXPECT_TRUE(near(axis.x, 0.0, kAxisTolerance));
    EXPECT_TRUE(near(axis.y, 1.0, kAxisTolerance));
    EXPECT_TRUE(near(axis.z, 0.0, kAxisTolerance));
  }
}

TEST_F(DescriptionTest, OnlyTheWheelJointsMove)
{
  // joint_states carries exactly the two wheel joints; any other movable joint would leave
  // robot_state_publisher without a value for it.
  std::set<std::string> movable;
  for (const auto& entry : model_.joints_)
  {
    if (entry.second->type != urdf::Joint::FIXED)
    {
      movable.insert(entry.first);
    }
  }
  EXPECT_EQ(movable, (std::set<std::string>{ "left_wheel_joint", "right_wheel_joint" }));
}

TEST_F(DescriptionTest, WheelSeparationMatchesYaml)
{
  const double separation = param("wheel_separation");
  urdf::JointConstSharedPtr left = joint("left_wheel_joint");
  urdf::JointConstSharedPtr right = joint("right_wheel_joint");
  ASSERT_TRUE(left && right);
  const urdf::Vector3& pl = left->parent_to_joint_origin_transform.position;
  const urdf::Vector3& pr = right->parent_to_joint_origin_transform.position;
  EXPECT_TRUE(near(pl.y - pr.y, separation, kLengthTolerance)) << "wheel_separation (y_left - y_right)";
  // Symmetric about base_link, the left wheel at +y (REP 103).
  EXPECT_TRUE(near(pl.y, separation / 2.0, kLengthTolerance)) << "left wheel y";
  EXPECT_TRUE(near(pr.y, -separation / 2.0, kLengthTolerance)) << "right wheel y";
  // The axle passes through the base_link origin P (the pose the simulator reports).
  EXPECT_TRUE(near(pl.x, 0.0, kLengthTolerance)) << "left wheel x";
  EXPECT_TRUE(near(pr.x, 0.0, kLengthTolerance)) << "right wheel x";
}

TEST_F(DescriptionTest, WheelRadiusMatchesYaml)
{
  const double radius = param("wheel_radius");
  for (const WheelSpec& wheel : kWheels)
  {
    SCOPED_TRACE(wheel.link);
    urdf::JointConstSharedPtr j = joint(wheel.joint);
    ASSERT_TRUE(j != nullptr);
    // base_link lies on the ground: the axle is one wheel radius above it.
    EXPECT_TRUE(near(j->parent_to_joint_origin_transform.position.z, radius, kLengthTolerance))
        << "wheel axle height";

    urdf::LinkConstSharedPtr link = model_.getLink(wheel.link);
    ASSERT_TRUE(link != nullptr) << "link '" << wheel.link << "' missing";
    int tyres = 0;
    auto check = [&](const urdf::GeometrySharedPtr& geometry, const urdf::Pose& origin, const char* what) {
      ASSERT_TRUE(geometry != nullptr) << what << " without geometry";
      if (geometry->type != urdf::Geometry::CYLINDER)
      {
        return;  // decorations (the hub spoke) are not tyres
      }
      const auto cylinder = std::dynamic_pointer_cast<const urdf::Cylinder>(geometry);
      ASSERT_TRUE(cylinder != nullptr);
      EXPECT_TRUE(near(cylinder->radius, radius, kLengthTolerance)) << what << " cylinder radius";
      const urdf::Vector3 axis = cylinderAxis(origin);
      EXPECT_TRUE(near(std::fabs(axis.y), 1.0, kAxisTolerance)) << what << " cylinder not along the wheel axis";
      ++tyres;
    };
    int collisions = 0;
    for (const urdf::CollisionSharedPtr& collision : link->collision_array)
    {
      check(collision->geometry, collision->origin, "collision");
      ++collisions;
    }
    const int collision_tyres = tyres;
    for (const urdf::VisualSharedPtr& visual : link->visual_array)
    {
      check(visual->geometry, visual->origin, "visual");
    }
    EXPECT_GE(collision_tyres, 1) << "no collision cylinder";
    EXPECT_GE(tyres - collision_tyres, 1) << "no visual cylinder";
    EXPECT_GE(collisions, 1);
  }
}

TEST_F(DescriptionTest, InertialsMatchYaml)
{
  urdf::LinkConstSharedPtr base = model_.getLink(kBaseLink);
  ASSERT_TRUE(base != nullptr);
  EXPECT_TRUE(base->inertial == nullptr) << "the root link must carry no inertia (KDL ignores it with a warning)";

  // The chassis: fixed to base_link without offset, so its inertial origin is in base_link's frame.
  urdf::JointConstSharedPtr chassis_joint = model_.getLink(kChassisLink) != nullptr
                                                ? model_.getLink(kChassisLink)->parent_joint
                                                : nullptr;
  ASSERT_TRUE(chassis_joint != nullptr) << "link '" << kChassisLink << "' missing or without parent joint";
  EXPECT_EQ(chassis_joint->type, urdf::Joint::FIXED);
  EXPECT_EQ(chassis_joint->parent_link_name, kBaseLink);
  const urdf::Pose& mount = chassis_joint->parent_to_joint_origin_transform;
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
  mount.rotation.getRPY(roll, pitch, yaw);
  EXPECT_TRUE(near(mount.position.x, 0.0, kLengthTolerance) && near(mount.position.y, 0.0, kLengthTolerance) &&
              near(yaw, 0.0, kAxisTolerance))
      << "chassis_link must coincide with base_link in the plane";
  urdf::LinkConstSharedPtr chassis = model_.getLink(kChassisLink);
  ASSERT_TRUE(chassis->inertial != nullptr) << "chassis_link without inertial";
  EXPECT_TRUE(relativelyNear(chassis->inertial->mass, param("chassis_mass"))) << "chassis_mass";
  EXPECT_TRUE(relativelyNear(chassis->inertial->izz, param("chassis_inertia"))) << "chassis_inertia (izz)";
  EXPECT_TRUE(near(chassis->inertial->origin.position.x, param("com_offset"), kLengthTolerance)) << "com_offset";
  EXPECT_TRUE(near(chassis->inertial->origin.position.y, 0.0, kLengthTolerance)) << "centre of mass off the axis";

  for (const WheelSpec& wheel : kWheels)
  {
    SCOPED_TRACE(wheel.link);
    urdf::LinkConstSharedPtr link = model_.getLink(wheel.link);
    ASSERT_TRUE(link != nullptr && link->inertial != nullptr) << "wheel without inertial";
    const urdf::Inertial& in = *link->inertial;
    in.origin.rotation.getRPY(roll, pitch, yaw);
    EXPECT_TRUE(near(roll, 0.0, kAxisTolerance) && near(pitch, 0.0, kAxisTolerance) && near(yaw, 0.0, kAxisTolerance))
        << "wheel inertia frame must be the joint frame (axis y)";
    EXPECT_TRUE(relativelyNear(in.mass, param("wheel_mass"))) << "wheel_mass";
    EXPECT_TRUE(relativelyNear(in.iyy, param("wheel_inertia"))) << "wheel_inertia (iyy, about the axis)";
    EXPECT_TRUE(relativelyNear(in.ixx, param("wheel_inertia_diameter"))) << "wheel_inertia_diameter (ixx)";
    EXPECT_TRUE(relativelyNear(in.izz, param("wheel_inertia_diameter"))) << "wheel_inertia_diameter (izz)";
  }
}

}  // namespace

int main(int argc, char** argv)
{
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
