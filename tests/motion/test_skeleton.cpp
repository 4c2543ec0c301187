#include <gtest/gtest.h>

#include <numbers>

#include "orate/core/error.hpp"
#include "orate/motion/skeleton.hpp"

namespace orate::motion {
namespace {

constexpr double kLengthTolerance = 1e-12;

TEST(Skeleton, ForwardKinematicsOfATwoBoneArm) {
  Skeleton s;
  const int shoulder = s.add_joint({.name = "Shoulder", .offset = {0, 1, 0},
                                    .channels = default_root_channels()});
  const int elbow = s.add_joint({.name = "Elbow", .parent = shoulder, .offset = {1, 0, 0}});
  const int wrist = s.add_joint({.name = "Wrist", .parent = elbow, .offset = {1, 0, 0}});
  Pose pose = s.rest_pose();
  pose.rotations[static_cast<std::size_t>(shoulder)] = Quat(Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitZ()));
  pose.rotations[static_cast<std::size_t>(elbow)] = Quat(Eigen::AngleAxisd(-std::numbers::pi / 2, Vec3::UnitZ()));
  const auto world = forward_kinematics(s, pose);
  EXPECT_NEAR((world[static_cast<std::size_t>(elbow)].position - Vec3(0, 2, 0)).norm(), 0.0, kLengthTolerance);
  EXPECT_NEAR((world[static_cast<std::size_t>(wrist)].position - Vec3(1, 2, 0)).norm(), 0.0, kLengthTolerance);
  EXPECT_EQ(s.children(shoulder), std::vector<int>{elbow});
  EXPECT_TRUE(s.is_ancestor(shoulder, wrist));
  EXPECT_FALSE(s.is_ancestor(wrist, shoulder));
  EXPECT_EQ(s.channel_count(), 12);
}

TEST(Skeleton, RejectsBadJoints) {
  Skeleton s;
  s.add_joint({.name = "Hips"});
  EXPECT_THROW(s.add_joint({.name = "Hips"}), orate::Error);
  EXPECT_THROW(s.add_joint({.name = ""}), orate::Error);
  EXPECT_THROW(s.add_joint({.name = "Spine", .parent = 5}), orate::Error);
  EXPECT_THROW(s.add_joint({.name = "Twice", .parent = 0,
                            .channels = {Channel::x_rotation, Channel::x_rotation}}),
               orate::Error);
  EXPECT_EQ(s.find("Missing"), std::nullopt);
  EXPECT_THROW(s.index_of("Missing"), orate::Error);
}

TEST(Skeleton, RotationOrderFollowsChannels) {
  Skeleton s;
  const int a = s.add_joint({.name = "A", .channels = {Channel::y_position, Channel::x_rotation,
                                                       Channel::z_rotation, Channel::y_rotation}});
  const int b = s.add_joint({.name = "B", .parent = a, .channels = {Channel::z_rotation}});
  EXPECT_EQ(s.rotation_order(a), (EulerOrder{Axis::x, Axis::z, Axis::y}));
  EXPECT_EQ(s.rotation_order(b), (EulerOrder{Axis::z, Axis::x, Axis::y}));
}

TEST(Skeleton, ChannelNames) {
  EXPECT_EQ(parse_channel_name("xrotation"), Channel::x_rotation);
  EXPECT_EQ(parse_channel_name("Zposition"), Channel::z_position);
  EXPECT_EQ(parse_channel_name("Wrotation"), std::nullopt);
  EXPECT_EQ(channel_name(Channel::y_rotation), "Yrotation");
}

TEST(Skeleton, CheckPoseNamesTheProblem) {
  Skeleton s;
  s.add_joint({.name = "Hips"});
  Pose pose = s.rest_pose();
  pose.translations[0].x() = std::numeric_limits<double>::quiet_NaN();
  try {
    check_pose(s, pose, "frame 3");
    FAIL() << "no error";
  } catch (const orate::Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 3: joint 'Hips'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(forward_kinematics(s, Pose{}), orate::Error);
}

}  // namespace
}  // namespace orate::motion
