#include <gtest/gtest.h>

#include "motion_test_support.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/clip.hpp"

namespace orate::motion {
namespace {

constexpr double kAngleTolerance = 1e-9;  // degrees
constexpr double kLengthTolerance = 1e-9;

TEST(Clip, InterpolateAndSample) {
  Skeleton s;
  s.add_joint({.name = "Root", .channels = default_root_channels()});
  Clip clip;
  clip.skeleton = s;
  clip.frame_rate = 10.0;
  for (int f = 0; f < 3; ++f) {
    Pose pose = s.rest_pose();
    pose.rotations[0] = Quat(Eigen::AngleAxisd(0.2 * f, Vec3::UnitY()));
    pose.translations[0] = Vec3(f, 0, 0);
    clip.frames.push_back(pose);
  }
  const Pose middle = sample(clip, 0.15);
  EXPECT_NEAR(middle.translations[0].x(), 1.5, kLengthTolerance);
  EXPECT_LT(angle_between_degrees(middle.rotations[0], Quat(Eigen::AngleAxisd(0.3, Vec3::UnitY()))),
            kAngleTolerance);
  EXPECT_NEAR(sample(clip, 99.0).translations[0].x(), 2.0, kLengthTolerance);  // clamped
  EXPECT_NEAR(sample(clip, -1.0).translations[0].x(), 0.0, kLengthTolerance);
  EXPECT_THROW(interpolate(clip.frames[0], clip.frames[1], 1.5), orate::Error);
}

TEST(Clip, ResampleKeepsDurationAndMotion) {
  const Skeleton skeleton = test::make_mixamo_skeleton();
  const Clip at_120 = test::make_wavy_clip(skeleton, skeleton.rest_pose(), 240, 120.0, 40.0);
  const Clip at_30 = resample(at_120, 30.0);
  EXPECT_EQ(at_30.frame_count(), 60);
  EXPECT_DOUBLE_EQ(at_30.duration(), at_120.duration());
  // Every 4th frame of the 120 fps clip is a 30 fps frame exactly.
  for (int f = 0; f < at_30.frame_count(); ++f) {
    for (int j = 0; j < skeleton.size(); ++j) {
      EXPECT_LT(angle_between_degrees(at_30.frames[f].rotations[j], at_120.frames[4 * f].rotations[j]),
                1e-6);
    }
  }
  // Up and down again: smooth motion comes back close to where it was.
  const Clip at_60 = resample(at_30, 60.0);
  EXPECT_EQ(at_60.frame_count(), 120);
  const Clip back = resample(at_60, 30.0);
  for (int j = 0; j < skeleton.size(); ++j)
    EXPECT_LT(angle_between_degrees(back.frames[20].rotations[j], at_30.frames[20].rotations[j]), 1e-6);
  EXPECT_THROW(resample(at_30, 0.0), orate::Error);
  EXPECT_THROW(resample(at_30, 5000.0), orate::Error);
}

TEST(Clip, SliceTakesAHalfOpenRange) {
  const Skeleton skeleton = test::make_mixamo_skeleton();
  const Clip clip = test::make_wavy_clip(skeleton, skeleton.rest_pose(), 50, 30.0, 20.0);
  const Clip part = slice(clip, 10, 25);
  ASSERT_EQ(part.frame_count(), 15);
  EXPECT_LT(angle_between_degrees(part.frames[0].rotations[5], clip.frames[10].rotations[5]), 1e-12);
  EXPECT_LT(angle_between_degrees(part.frames[14].rotations[5], clip.frames[24].rotations[5]), 1e-12);
  EXPECT_THROW(slice(clip, 10, 10), orate::Error);
  EXPECT_THROW(slice(clip, -1, 5), orate::Error);
  EXPECT_THROW(slice(clip, 0, 51), orate::Error);
}

TEST(Clip, UnitAndBasisChangesMoveTheWorldPositions) {
  const Skeleton skeleton = test::make_mixamo_skeleton();
  const Clip clip = test::make_wavy_clip(skeleton, skeleton.rest_pose(), 10, 30.0, 30.0);
  const Clip centimetres = change_length_unit(clip, 100.0);
  const Mat3 turn = z_up_to_y_up().transpose();  // Y-up to Z-up
  const Clip z_up = change_basis(clip, turn);
  for (int f = 0; f < clip.frame_count(); ++f) {
    const auto world = forward_kinematics(clip.skeleton, clip.frames[f]);
    const auto scaled = forward_kinematics(centimetres.skeleton, centimetres.frames[f]);
    const auto turned = forward_kinematics(z_up.skeleton, z_up.frames[f]);
    for (std::size_t j = 0; j < world.size(); ++j) {
      EXPECT_LT((scaled[j].position - 100.0 * world[j].position).norm(), 1e-9);
      EXPECT_LT((turned[j].position - turn * world[j].position).norm(), 1e-9);
    }
  }
  // Up (+Y) becomes +Z.
  EXPECT_TRUE((turn * Vec3::UnitY()).isApprox(Vec3::UnitZ()));
  EXPECT_THROW(change_length_unit(clip, -1.0), orate::Error);
  EXPECT_THROW(change_basis(clip, 2.0 * Mat3::Identity()), orate::Error);
}

}  // namespace
}  // namespace orate::motion
