// Retargeting the Bandai Namco gesture takes onto the ZEGGS skeleton, as `orate motion-db build`
// does (src/body/build.cpp). Skips itself when ../shared/data is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "motion_data_support.hpp"
#include "motion_test_support.hpp"
#include "orate/motion/bvh.hpp"
#include "orate/motion/clip.hpp"
#include "orate/motion/retarget.hpp"
#include "test_data.hpp"

namespace orate::motion {
namespace {

using test::bandai_files;
using test::kZeggs;

// As the database build: the take's own reference, the ZEGGS take's rest pose, 30 fps.
Clip retarget_onto(const Clip& source, const HumanoidReference& target) {
  const Retargeter retargeter(prepare_humanoid(source, map_bones(source.skeleton)), target);
  const Clip out = retargeter.retarget(source);
  return std::abs(out.frame_rate - 30.0) > 1e-9 ? resample(out, 30.0) : out;
}

double step_degrees(const Clip& clip, int frame, int joint) {
  return angle_between_degrees(clip.frames[frame - 1].rotations[joint],
                               clip.frames[frame].rotations[joint]);
}

// The mean axis the left elbow bends about, in the upper arm's frame, over the frames bent by
// 20 degrees or more; nullopt when fewer than 10 are.
std::optional<Vec3> left_elbow_hinge(const Clip& clip, const BoneMap& bones) {
  Vec3 sum = Vec3::Zero();
  int count = 0;
  for (const Pose& pose : clip.frames) {
    const auto world = forward_kinematics(clip.skeleton, pose);
    const auto at = [&](Bone bone) { return world[bones.require(bone)].position; };
    const Quat to_local = world[bones.require(Bone::left_upper_arm)].rotation.conjugate();
    const Vec3 a = (to_local * (at(Bone::left_lower_arm) - at(Bone::left_upper_arm))).normalized();
    const Vec3 b = (to_local * (at(Bone::left_hand) - at(Bone::left_lower_arm))).normalized();
    const Vec3 axis = a.cross(b);
    if (axis.norm() < std::sin(20.0 * std::numbers::pi / 180.0)) continue;
    sum += axis.normalized();
    ++count;
  }
  if (count < 10) return std::nullopt;
  return sum.normalized();
}

TEST(RetargetData, BandaiTakesKeepEveryJointsFrameToFrameStep) {
  const auto zeggs_path = orate::test::data_file(kZeggs);
  const auto files = bandai_files();
  if (zeggs_path.empty() || files.empty()) GTEST_SKIP() << "shared data not available";
  const Clip zeggs = read_bvh(zeggs_path);
  const HumanoidReference target = prepare_humanoid(zeggs, map_bones(zeggs.skeleton));
  double worst_source = 0.0;
  double worst_result = 0.0;
  for (const auto& file : files) {
    const Clip source = read_bvh(file);
    const BoneMap source_bones = map_bones(source.skeleton);
    const Clip result = retarget_onto(source, target);
    ASSERT_EQ(result.frame_count(), source.frame_count()) << file;
    // A mapped joint turns from frame to frame exactly as its source joint does: retargeting
    // adds no flip of its own (the source's fastest turns are its own, see docs/motion.md).
    for (Bone bone : all_bones()) {
      const auto from = source_bones.find(bone);
      const auto to = target.bones.find(bone);
      if (!from || !to) continue;
      for (int f = 1; f < source.frame_count(); ++f) {
        const double a = step_degrees(source, f, *from);
        const double b = step_degrees(result, f, *to);
        ASSERT_NEAR(b, a, 1e-6) << file.filename() << " " << bone_name(bone) << " frame " << f;
        worst_source = std::max(worst_source, a);
        worst_result = std::max(worst_result, b);
      }
    }
  }
  EXPECT_LT(worst_result, 70.0);  // the source's own fastest turn: 64.3 degrees in one frame
  EXPECT_NEAR(worst_result, worst_source, 1e-6);
}

TEST(RetargetData, BandaiElbowsBendAboutTheZeggsElbowHinge) {
  // Each take's reference is its first frame, whose arm twist differs from take to take (up to
  // 100 degrees from the canonical T-pose's); the elbow hinge sets it instead.
  const auto zeggs_path = orate::test::data_file(kZeggs);
  const auto files = bandai_files();
  if (zeggs_path.empty() || files.empty()) GTEST_SKIP() << "shared data not available";
  const Clip zeggs = read_bvh(zeggs_path);
  const BoneMap zeggs_bones = map_bones(zeggs.skeleton);
  const HumanoidReference target = prepare_humanoid(zeggs, zeggs_bones);
  const auto zeggs_hinge = left_elbow_hinge(zeggs, zeggs_bones);
  ASSERT_TRUE(zeggs_hinge);
  int measured = 0;
  for (const auto& file : files) {
    const auto hinge = left_elbow_hinge(retarget_onto(read_bvh(file), target), zeggs_bones);
    if (!hinge) continue;
    ++measured;
    EXPECT_LT(test::angle_degrees(*hinge, *zeggs_hinge), 10.0) << file.filename();
  }
  EXPECT_GT(measured, 60);
}

}  // namespace
}  // namespace orate::motion
