#include <gtest/gtest.h>

#include "motion_test_support.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/analysis.hpp"
#include "orate/motion/clip.hpp"
#include "orate/motion/retarget.hpp"

namespace orate::motion {
namespace {

// Bones aimed by both T-poses at mapped joints: their world directions carry over exactly, up to
// rounding.
constexpr double kDirectionToleranceDegrees = 0.5;

TEST(TPose, MixamoRestIsAlreadyATPose) {
  const Skeleton s = test::make_mixamo_skeleton();
  const BoneMap bones = map_bones(s);
  EXPECT_TRUE(detect_up_axis(s, bones, s.rest_pose()).isApprox(Vec3::UnitY()));
  EXPECT_TRUE(is_upright(s, bones, s.rest_pose(), Vec3::UnitY()));
  const Pose t_pose = make_t_pose(s, bones, s.rest_pose(), Vec3::UnitY());
  for (int j = 0; j < s.size(); ++j)
    EXPECT_LT(angle_between_degrees(t_pose.rotations[j], Quat::Identity()), 1e-6) << s.joint(j).name;
}

TEST(TPose, StandsUpATangledRestPose) {
  const test::BandaiLike bandai = test::make_bandai_like_skeleton();
  const BoneMap bones = map_bones(bandai.skeleton);
  EXPECT_FALSE(is_upright(bandai.skeleton, bones, bandai.skeleton.rest_pose(), Vec3::UnitY()));
  EXPECT_TRUE(is_upright(bandai.skeleton, bones, bandai.standing_pose, Vec3::UnitY()));
  // From a slightly bent standing pose the builder straightens every limb.
  Clip bent = test::make_wavy_clip(bandai.skeleton, bandai.standing_pose, 1, 30.0, 15.0);
  const Pose t_pose = make_t_pose(bandai.skeleton, bones, bent.frames[0], Vec3::UnitY());
  const auto world = forward_kinematics(bandai.skeleton, t_pose);
  auto direction = [&](Bone from, Bone to) {
    return Vec3(world[static_cast<std::size_t>(bones.require(to))].position -
                world[static_cast<std::size_t>(bones.require(from))].position);
  };
  EXPECT_LT(test::angle_degrees(direction(Bone::left_upper_arm, Bone::left_lower_arm), Vec3::UnitX()), 1e-6);
  EXPECT_LT(test::angle_degrees(direction(Bone::right_lower_arm, Bone::right_hand), -Vec3::UnitX()), 1e-6);
  EXPECT_LT(test::angle_degrees(direction(Bone::left_upper_leg, Bone::left_lower_leg), -Vec3::UnitY()), 1e-6);
  EXPECT_LT(test::angle_degrees(direction(Bone::spine, Bone::chest), Vec3::UnitY()), 1e-6);
  EXPECT_LT(test::angle_degrees(direction(Bone::neck, Bone::head), Vec3::UnitY()), 1e-6);
}

TEST(Retarget, BandaiLikeToMixamoKeepsBoneDirectionsAndScalesTheRoot) {
  const test::BandaiLike bandai = test::make_bandai_like_skeleton();
  const Clip source = test::make_wavy_clip(bandai.skeleton, bandai.standing_pose, 90, 30.0, 35.0);
  const BoneMap source_bones = map_bones(source.skeleton);
  const Skeleton avatar = test::make_mixamo_skeleton();
  const BoneMap avatar_bones = map_bones(avatar);
  HumanoidReference from = prepare_humanoid(source, source_bones);  // rest is tangled: frame 0
  HumanoidReference to = prepare_humanoid(avatar, avatar_bones, avatar.rest_pose());
  const Retargeter retargeter(from, to);
  // Both stand along +Y; the facing is snapped to a world axis, so the basis is an axis turn.
  EXPECT_TRUE((retargeter.basis() * Vec3::UnitY()).isApprox(Vec3::UnitY(), 1e-9));
  EXPECT_NEAR(retargeter.basis().cwiseAbs().sum(), 3.0, 1e-9);
  EXPECT_NEAR(retargeter.root_scale(), 0.84 / 79.0, 1e-3);
  const Clip result = retargeter.retarget(source);
  ASSERT_EQ(result.frame_count(), source.frame_count());
  EXPECT_DOUBLE_EQ(result.frame_rate, 30.0);
  const Mat3 basis = retargeter.basis();
  EXPECT_LT(test::worst_direction_error(source, source_bones, result, avatar_bones, basis),
            kDirectionToleranceDegrees);
  EXPECT_LT(test::worst_direction_error(source, source_bones, result, avatar_bones, basis,
                                        test::kNeckBones),
            kDirectionToleranceDegrees);
  const int source_hips = source_bones.require(Bone::hips);
  const int target_hips = avatar_bones.require(Bone::hips);
  for (int f = 0; f < source.frame_count(); ++f) {
    const Vec3 a = forward_kinematics(source.skeleton, source.frames[f])[source_hips].position;
    const Vec3 b = forward_kinematics(result.skeleton, result.frames[f])[target_hips].position;
    EXPECT_LT((b - a * retargeter.root_scale()).norm(), 1e-9);
  }
}

// A Bandai-like take whose arms are turned about their own length by `twist_degrees` throughout
// (as a relaxed actor holds them) while both elbows flex about their anatomical hinge: across the
// bone and the forward direction in the straight-armed standing pose.
Clip make_twisted_arm_clip(const test::BandaiLike& bandai, double twist_degrees) {
  const Skeleton& s = bandai.skeleton;
  const BoneMap bones = map_bones(s);
  const auto standing = forward_kinematics(s, bandai.standing_pose);
  Clip clip;
  clip.skeleton = s;
  clip.frame_rate = 30.0;
  for (int f = 0; f < 60; ++f) {
    Pose pose = bandai.standing_pose;
    const double bend = (5.0 + 80.0 * f / 59.0) * std::numbers::pi / 180.0;
    for (auto [upper, lower] : {std::pair{Bone::left_upper_arm, Bone::left_lower_arm},
                                {Bone::right_upper_arm, Bone::right_lower_arm}}) {
      const int u = bones.require(upper);
      const int l = bones.require(lower);
      const Vec3 along = (standing[l].position - standing[u].position).normalized();
      const Vec3 hinge = along.cross(Vec3::UnitZ());
      const Quat twist(Eigen::AngleAxisd(twist_degrees * std::numbers::pi / 180.0, along));
      const Quat parent = standing[s.joint(u).parent].rotation;
      const Quat upper_world = twist * standing[u].rotation;
      const Quat lower_world = twist * Quat(Eigen::AngleAxisd(bend, hinge)) * standing[l].rotation;
      pose.rotations[u] = (parent.conjugate() * upper_world).normalized();
      pose.rotations[l] = (upper_world.conjugate() * lower_world).normalized();
    }
    clip.frames.push_back(pose);
  }
  return clip;
}

// The axis an elbow bends about, in the upper arm's frame (a x b for the upper and lower arm
// directions), on frame f.
Vec3 elbow_axis(const Clip& clip, const BoneMap& bones, int f, Bone upper, Bone lower, Bone hand) {
  const auto world = forward_kinematics(clip.skeleton, clip.frames[f]);
  const auto at = [&](Bone bone) { return world[bones.require(bone)].position; };
  const Quat to_local = world[bones.require(upper)].rotation.conjugate();
  return (to_local * (at(lower) - at(upper))).cross(to_local * (at(hand) - at(lower))).normalized();
}

TEST(Retarget, ElbowsBendAboutTheTargetsHingeWhateverTheTwistOfTheFirstFrame) {
  // The first frame is the source's reference: its twist must not be taken for the T-pose's.
  const test::BandaiLike bandai = test::make_bandai_like_skeleton();
  const Skeleton avatar = test::make_mixamo_skeleton();
  const BoneMap avatar_bones = map_bones(avatar);
  for (double twist : {0.0, 70.0, -120.0}) {
    const Clip source = make_twisted_arm_clip(bandai, twist);
    const Clip result = retarget(source, map_bones(source.skeleton), avatar, avatar_bones);
    // Mixamo's T-pose: arms along +-X with an identity frame, forward +Z: the left elbow bends
    // about -Y, the right about +Y.
    for (int f = 20; f < result.frame_count(); ++f) {
      EXPECT_LT(test::angle_degrees(elbow_axis(result, avatar_bones, f, Bone::left_upper_arm,
                                               Bone::left_lower_arm, Bone::left_hand),
                                    -Vec3::UnitY()),
                1e-6)
          << "twist " << twist << " frame " << f;
      EXPECT_LT(test::angle_degrees(elbow_axis(result, avatar_bones, f, Bone::right_upper_arm,
                                               Bone::right_lower_arm, Bone::right_hand),
                                    Vec3::UnitY()),
                1e-6)
          << "twist " << twist << " frame " << f;
    }
  }
}

TEST(Retarget, ZUpCentimetreSourceToYUpMetreTarget) {
  // A Mixamo-like source turned Z-up and scaled to centimetres; the target is Y-up metres.
  const Skeleton avatar = test::make_mixamo_skeleton();
  const Clip y_up = test::make_wavy_clip(avatar, avatar.rest_pose(), 60, 30.0, 30.0);
  const Clip source = change_length_unit(change_basis(y_up, z_up_to_y_up().transpose()), 100.0);
  const BoneMap bones = map_bones(source.skeleton);
  EXPECT_TRUE(detect_up_axis(source, bones).isApprox(Vec3::UnitZ()));
  const Clip result = retarget(source, bones, avatar, map_bones(avatar));
  // Back in Y-up metres the motion is the original one.
  for (int f = 0; f < y_up.frame_count(); ++f) {
    const auto expected = forward_kinematics(avatar, y_up.frames[f]);
    const auto got = forward_kinematics(avatar, result.frames[f]);
    for (std::size_t j = 0; j < expected.size(); ++j)
      ASSERT_LT((expected[j].position - got[j].position).norm(), 1e-6) << avatar.joint(static_cast<int>(j)).name;
  }
}

TEST(Retarget, UnmappedJointsKeepTheirTPoseAndShorterLegsLowerTheRoot) {
  Skeleton tall = test::make_mixamo_skeleton();
  const BoneMap bones = map_bones(tall);
  // A target with shorter legs (0.6 instead of 0.84).
  Skeleton short_legs;
  for (const Joint& joint : tall.joints()) {
    Joint copy = joint;
    if (joint.name == "LeftLeg" || joint.name == "RightLeg" || joint.name == "LeftFoot" ||
        joint.name == "RightFoot")
      copy.offset *= 0.6 / 0.84;
    short_legs.add_joint(copy);
  }
  const Clip source = test::make_wavy_clip(tall, tall.rest_pose(), 30, 30.0, 20.0);
  const Clip result = retarget(source, bones, short_legs, map_bones(short_legs));
  const int hips = bones.require(Bone::hips);
  for (int f = 0; f < source.frame_count(); ++f) {
    const double source_height = forward_kinematics(tall, source.frames[f])[hips].position.y();
    const double target_height = forward_kinematics(short_legs, result.frames[f])[hips].position.y();
    EXPECT_NEAR(target_height, source_height * 0.6 / 0.84, 1e-9);
  }
  // End joints (HeadTop_End, toes' ends) are not mapped: they keep their rest rotation.
  const int head_top = short_legs.index_of("HeadTop_End");
  for (const Pose& pose : result.frames)
    EXPECT_LT(angle_between_degrees(pose.rotations[head_top], Quat::Identity()), 1e-9);
}

TEST(Retarget, RefusesNonHumanoids) {
  Skeleton robot;
  robot.add_joint({.name = "Base"});
  Clip clip;
  clip.skeleton = robot;
  clip.frames.push_back(robot.rest_pose());
  const Skeleton avatar = test::make_mixamo_skeleton();
  EXPECT_THROW(retarget(clip, BoneMap{}, avatar, map_bones(avatar)), orate::Error);
}

}  // namespace
}  // namespace orate::motion
