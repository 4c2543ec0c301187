#include <gtest/gtest.h>

#include <numbers>

#include "motion_test_support.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/analysis.hpp"
#include "orate/motion/clip.hpp"

namespace orate::motion {
namespace {

constexpr double kTolerance = 1e-9;

// The Mixamo skeleton gliding along +X at `speed` units per second, not moving otherwise.
Clip gliding_clip(double speed, int frames, double fps) {
  const Skeleton s = test::make_mixamo_skeleton();
  Clip clip;
  clip.skeleton = s;
  clip.frame_rate = fps;
  for (int f = 0; f < frames; ++f) {
    Pose pose = s.rest_pose();
    pose.translations[0].x() += speed * f / fps;
    clip.frames.push_back(pose);
  }
  return clip;
}

TEST(Analysis, VelocitiesOfAGlide) {
  const Clip clip = gliding_clip(2.0, 10, 30.0);
  const BoneMap bones = map_bones(clip.skeleton);
  const std::vector<int> joints = {bones.require(Bone::head), bones.require(Bone::left_hand)};
  const JointTrajectories positions = joint_positions(clip, joints);
  EXPECT_EQ(positions.frame_count, 10);
  EXPECT_NEAR(positions.at(3, 0).x() - positions.at(0, 0).x(), 0.2, kTolerance);
  const JointTrajectories velocities = joint_velocities(positions);
  for (int f = 0; f < 10; ++f)
    for (int k = 0; k < 2; ++k) EXPECT_TRUE(velocities.at(f, k).isApprox(Vec3(2, 0, 0), 1e-9));
  // Nine salient joints, each at 2 units/s.
  for (double strength : motion_strength(clip, bones)) EXPECT_NEAR(strength, 18.0, 1e-9);
  // Relative to the body nothing moves.
  for (double strength : motion_strength(clip, bones, {.space = TrajectorySpace::heading}))
    EXPECT_NEAR(strength, 0.0, 1e-9);
  // Per leg length: the legs are 0.84 long.
  EXPECT_NEAR(leg_length(clip.skeleton, bones), 0.84, 1e-12);
  EXPECT_NEAR(motion_strength(clip, bones, {.per_leg_length = true})[4], 18.0 / 0.84, 1e-9);
}

TEST(Analysis, HeadingSpaceIgnoresWhereTheBodyIsAndWhichWayItFaces) {
  const Skeleton s = test::make_mixamo_skeleton();
  const Clip clip = test::make_wavy_clip(s, s.rest_pose(), 20, 30.0, 25.0);
  // The same motion turned 70 degrees about the vertical and moved.
  Clip turned = change_basis(clip, Eigen::AngleAxisd(1.2, Vec3::UnitY()).toRotationMatrix());
  for (Pose& pose : turned.frames) pose.translations[0] += Vec3(3, 0, -2);
  const BoneMap bones = map_bones(s);
  std::vector<int> joints;
  for (Bone bone : salient_bones()) joints.push_back(bones.require(bone));
  const TrajectoryOptions heading{.space = TrajectorySpace::heading};
  const auto a = joint_positions(clip, joints, heading, &bones);
  const auto b = joint_positions(turned, joints, heading, &bones);
  for (std::size_t i = 0; i < a.values.size(); ++i) EXPECT_LT((a.values[i] - b.values[i]).norm(), 1e-9);
  // In the rest pose the left hand is on the character's left (+X) at shoulder height.
  const Clip rest = slice(gliding_clip(0.0, 1, 30.0), 0, 1);
  const auto hand = joint_positions(rest, std::vector<int>{bones.require(Bone::left_hand)}, heading, &bones);
  EXPECT_GT(hand.at(0, 0).x(), 0.5);
  EXPECT_NEAR(hand.at(0, 0).z(), 0.0, 1e-9);
  EXPECT_THROW(joint_positions(clip, joints, heading, nullptr), orate::Error);
  EXPECT_THROW(joint_positions(clip, std::vector<int>{999}), orate::Error);
}

TEST(Analysis, WavingHandsMakeMotionStrength) {
  const Skeleton s = test::make_mixamo_skeleton();
  const BoneMap bones = map_bones(s);
  const Clip still = gliding_clip(0.0, 30, 30.0);
  const Clip moving = test::make_wavy_clip(s, s.rest_pose(), 30, 30.0, 20.0);
  double still_sum = 0.0, moving_sum = 0.0;
  for (double v : motion_strength(still, bones)) still_sum += v;
  for (double v : motion_strength(moving, bones, {.space = TrajectorySpace::heading})) moving_sum += v;
  EXPECT_NEAR(still_sum, 0.0, 1e-12);
  EXPECT_GT(moving_sum, 1.0);
}

}  // namespace
}  // namespace orate::motion
