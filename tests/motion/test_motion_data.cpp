// The motion module on real captures: the ZEGGS speech take (75 joints with fingers) and the
// Bandai Namco gesture takes (22 joints, every joint with 6 channels, a rest pose that is not a
// standing pose). Skips itself when ../shared/data is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "motion_data_support.hpp"
#include "motion_test_support.hpp"
#include "orate/motion/analysis.hpp"
#include "orate/motion/bvh.hpp"
#include "orate/motion/clip.hpp"
#include "orate/motion/retarget.hpp"
#include "test_data.hpp"

namespace orate::motion {
namespace {

constexpr double kAngleToleranceDegrees = 1e-4;
constexpr double kLengthTolerance = 1e-5;
// Arm and leg bones aimed at mapped joints in both T-poses keep their world direction.
constexpr double kDirectionToleranceDegrees = 1.0;

using test::bandai_files;
using test::kZeggs;

double hips_height_ratio_error(const Clip& source, const BoneMap& source_bones, const Clip& target,
                               const BoneMap& target_bones, const Retargeter& retargeter) {
  double worst = 0.0;
  const Vec3 source_up = retargeter.source().up;
  const Vec3 target_up = retargeter.target().up;
  for (int f = 0; f < source.frame_count(); ++f) {
    const double a = forward_kinematics(source.skeleton, source.frames[f])[source_bones.require(Bone::hips)]
                         .position.dot(source_up);
    const double b = forward_kinematics(target.skeleton, target.frames[f])[target_bones.require(Bone::hips)]
                         .position.dot(target_up);
    worst = std::max(worst, std::abs(b - a * retargeter.root_scale()));
  }
  return worst;
}

double rotation_error(const Clip& a, const Clip& b) {
  double worst = 0.0;
  for (int f = 0; f < a.frame_count(); ++f)
    for (int j = 0; j < a.skeleton.size(); ++j)
      worst = std::max(worst, angle_between_degrees(a.frames[f].rotations[j], b.frames[f].rotations[j]));
  return worst;
}

double translation_error(const Clip& a, const Clip& b) {
  double worst = 0.0;
  for (int f = 0; f < a.frame_count(); ++f)
    for (int j = 0; j < a.skeleton.size(); ++j)
      worst = std::max(worst, (a.frames[f].translations[j] - b.frames[f].translations[j]).norm());
  return worst;
}

TEST(ZeggsTake, ReadsAllFramesAndJoints) {
  const auto path = orate::test::data_file(kZeggs);
  if (path.empty()) GTEST_SKIP() << "shared data not available";
  const Clip clip = read_bvh(path);
  EXPECT_EQ(clip.skeleton.size(), 75);
  EXPECT_EQ(clip.frame_count(), 2065);
  EXPECT_DOUBLE_EQ(clip.frame_rate, 30.0);
  EXPECT_NEAR(clip.duration(), 68.83, 0.01);
  const BoneMap bones = map_bones(clip.skeleton, path.string());
  EXPECT_EQ(bones.rig, Rig::zeggs);
  EXPECT_EQ(bones.mapped_count(), kBoneCount);  // fingers included
  EXPECT_TRUE(detect_up_axis(clip, bones).isApprox(Vec3::UnitY()));
  EXPECT_TRUE(is_upright(clip.skeleton, bones, clip.skeleton.rest_pose(), Vec3::UnitY()));
  // Centimetres: legs of about 80 cm.
  EXPECT_GT(leg_length(clip.skeleton, bones), 60.0);
  EXPECT_LT(leg_length(clip.skeleton, bones), 100.0);
}

TEST(ZeggsTake, RoundTripGivesTheSamePoses) {
  const auto path = orate::test::data_file(kZeggs);
  if (path.empty()) GTEST_SKIP() << "shared data not available";
  const Clip clip = read_bvh(path);
  const auto out = orate::test::temp_dir("zeggs_roundtrip") / "copy.bvh";
  write_bvh(out, clip);
  const Clip back = read_bvh(out);
  ASSERT_EQ(back.skeleton.size(), clip.skeleton.size());
  ASSERT_EQ(back.frame_count(), clip.frame_count());
  for (int j = 0; j < clip.skeleton.size(); ++j) {
    EXPECT_EQ(back.skeleton.joint(j).name, clip.skeleton.joint(j).name);
    EXPECT_EQ(back.skeleton.joint(j).channels, clip.skeleton.joint(j).channels);
  }
  EXPECT_LT(rotation_error(clip, back), kAngleToleranceDegrees);
  EXPECT_LT(translation_error(clip, back), kLengthTolerance);
}

TEST(ZeggsTake, CrlfAndTabsReadTheSame) {
  const auto path = orate::test::data_file(kZeggs);
  if (path.empty()) GTEST_SKIP() << "shared data not available";
  const Clip clip = read_bvh(path);
  std::string text = format_bvh(slice(clip, 0, 60));
  std::string crlf;
  for (char c : text) {
    if (c == '\n') crlf += "\r\n";
    else if (c == ' ') crlf += "\t ";
    else crlf += c;
  }
  const Clip a = parse_bvh(text, "lf.bvh");
  const Clip b = parse_bvh(crlf, "crlf.bvh");
  EXPECT_LT(rotation_error(a, b), 1e-12);
  EXPECT_LT(translation_error(a, b), 1e-12);
}

TEST(ZeggsTake, ResampleTo120AndBack) {
  const auto path = orate::test::data_file(kZeggs);
  if (path.empty()) GTEST_SKIP() << "shared data not available";
  const Clip clip = slice(read_bvh(path), 0, 300);
  const Clip fast = resample(clip, 120.0);
  EXPECT_EQ(fast.frame_count(), 1200);
  // Written at 120 fps and read back: Frame Time 0.008333... gives 120 again.
  const Clip reread = parse_bvh(format_bvh(fast), "fast.bvh");
  EXPECT_DOUBLE_EQ(reread.frame_rate, 120.0);
  const Clip back = resample(reread, 30.0);
  ASSERT_EQ(back.frame_count(), clip.frame_count());
  EXPECT_LT(rotation_error(clip, back), 1e-3);
}

TEST(ZeggsTake, MotionStrengthPeaksWhenTheHandsMove) {
  const auto path = orate::test::data_file(kZeggs);
  if (path.empty()) GTEST_SKIP() << "shared data not available";
  const Clip clip = read_bvh(path);
  const BoneMap bones = map_bones(clip.skeleton);
  const std::vector<double> strength = motion_strength(clip, bones);
  ASSERT_EQ(strength.size(), 2065u);
  const double mean = std::accumulate(strength.begin(), strength.end(), 0.0) / static_cast<double>(strength.size());
  const double peak = *std::max_element(strength.begin(), strength.end());
  // A gesturing speaker: the nine salient joints together move tens of cm/s on average, with
  // strokes several times faster; never a negative or non-finite value.
  EXPECT_GT(mean, 10.0);
  EXPECT_LT(mean, 500.0);
  EXPECT_GT(peak, 3.0 * mean);
  for (double v : strength) ASSERT_TRUE(std::isfinite(v) && v >= 0.0);
  // Hands dominate: heading-space strength (body-relative) stays close to the world one for a
  // speaker standing in place.
  const auto relative = motion_strength(clip, bones, {.space = TrajectorySpace::heading});
  const double relative_mean = std::accumulate(relative.begin(), relative.end(), 0.0) / static_cast<double>(relative.size());
  EXPECT_GT(relative_mean, 0.5 * mean);
}

TEST(ZeggsTake, RetargetsToAMixamoStyleAvatar) {
  const auto path = orate::test::data_file(kZeggs);
  if (path.empty()) GTEST_SKIP() << "shared data not available";
  const Clip clip = read_bvh(path);
  const BoneMap bones = map_bones(clip.skeleton);
  const Skeleton avatar = test::make_mixamo_skeleton();
  const BoneMap avatar_bones = map_bones(avatar);
  const Retargeter retargeter(prepare_humanoid(clip, bones),
                              prepare_humanoid(avatar, avatar_bones, avatar.rest_pose()));
  EXPECT_TRUE(retargeter.basis().isApprox(Mat3::Identity(), 1e-9));
  const Clip result = retargeter.retarget(clip);
  EXPECT_LT(test::worst_direction_error(clip, bones, result, avatar_bones, retargeter.basis()),
            kDirectionToleranceDegrees);
  EXPECT_LT(hips_height_ratio_error(clip, bones, result, avatar_bones, retargeter), 1e-9);
  // Centimetres to metres through the leg lengths (ZEGGS legs about 0.8 m, the avatar's 0.84).
  EXPECT_NEAR(retargeter.root_scale(), 0.0105, 0.002);
  // The result is a valid BVH on the avatar skeleton.
  const Clip written = parse_bvh(format_bvh(slice(result, 0, 100)), "on_avatar.bvh");
  EXPECT_EQ(written.skeleton.size(), avatar.size());

  // The same take turned Z-up gives the same result on the Y-up avatar.
  const Clip z_up = change_basis(slice(clip, 0, 200), z_up_to_y_up().transpose());
  const Clip from_z_up = retarget(z_up, map_bones(z_up.skeleton), avatar, avatar_bones);
  for (int f = 0; f < 200; ++f) {
    const auto expected = forward_kinematics(avatar, result.frames[f]);
    const auto got = forward_kinematics(avatar, from_z_up.frames[f]);
    for (std::size_t j = 0; j < expected.size(); ++j)
      ASSERT_LT((expected[j].position - got[j].position).norm(), 1e-6);
  }
}

TEST(BandaiTakes, ReadEveryFile) {
  const auto files = bandai_files();
  if (files.empty()) GTEST_SKIP() << "shared data not available";
  EXPECT_GE(files.size(), 60u);
  for (const auto& file : files) {
    const Clip clip = read_bvh(file);
    EXPECT_EQ(clip.skeleton.size(), 22) << file;
    EXPECT_DOUBLE_EQ(clip.frame_rate, 30.0) << file;
    EXPECT_GT(clip.frame_count(), 10) << file;
    const BoneMap bones = map_bones(clip.skeleton, file.string());
    EXPECT_EQ(bones.rig, Rig::bandai) << file;
    EXPECT_TRUE(detect_up_axis(clip, bones).isApprox(Vec3::UnitY())) << file;
    // Bandai's rest pose is not a standing pose: the retargeter must start from a frame.
    EXPECT_FALSE(is_upright(clip.skeleton, bones, clip.skeleton.rest_pose(), Vec3::UnitY())) << file;
  }
}

TEST(BandaiTakes, RoundTrip) {
  const auto files = bandai_files();
  if (files.empty()) GTEST_SKIP() << "shared data not available";
  for (const auto& file : {files.front(), files.back()}) {
    const Clip clip = read_bvh(file);
    const Clip back = parse_bvh(format_bvh(clip), "copy.bvh");
    EXPECT_LT(rotation_error(clip, back), kAngleToleranceDegrees) << file;
    EXPECT_LT(translation_error(clip, back), kLengthTolerance) << file;
  }
}

TEST(BandaiTakes, RetargetToAMixamoStyleAvatar) {
  const auto files = bandai_files();
  if (files.empty()) GTEST_SKIP() << "shared data not available";
  const Skeleton avatar = test::make_mixamo_skeleton();
  const BoneMap avatar_bones = map_bones(avatar);
  const HumanoidReference to = prepare_humanoid(avatar, avatar_bones, avatar.rest_pose());
  int frames = 0;
  for (std::size_t i = 0; i < files.size(); i += 8) {  // a spread of contents and styles
    const Clip clip = read_bvh(files[i]);
    const BoneMap bones = map_bones(clip.skeleton);
    const Retargeter retargeter(prepare_humanoid(clip, bones), to);
    const Clip result = retargeter.retarget(clip);
    frames += result.frame_count();
    EXPECT_LT(test::worst_direction_error(clip, bones, result, avatar_bones, retargeter.basis()),
              kDirectionToleranceDegrees)
        << files[i];
    EXPECT_LT(hips_height_ratio_error(clip, bones, result, avatar_bones, retargeter), 1e-9) << files[i];
    EXPECT_TRUE((retargeter.basis() * Vec3::UnitY()).isApprox(Vec3::UnitY(), 1e-9)) << files[i];
    // Standing at the start: the avatar's hips are about its leg length above the floor.
    const double height = forward_kinematics(avatar, result.frames[0])[avatar_bones.require(Bone::hips)]
                              .position.y();
    EXPECT_NEAR(height, 0.95, 0.15) << files[i];
  }
  EXPECT_GT(frames, 500);
}

// A mixed database keeps one skeleton: Bandai gestures retargeted onto the ZEGGS skeleton.
TEST(BandaiTakes, RetargetOntoTheZeggsSkeleton) {
  const auto files = bandai_files();
  const auto zeggs_path = orate::test::data_file(kZeggs);
  if (files.empty() || zeggs_path.empty()) GTEST_SKIP() << "shared data not available";
  const Clip zeggs = read_bvh(zeggs_path);
  const BoneMap zeggs_bones = map_bones(zeggs.skeleton);
  const Clip gesture = read_bvh(files[files.size() / 2]);
  const BoneMap gesture_bones = map_bones(gesture.skeleton);
  const Retargeter retargeter(prepare_humanoid(gesture, gesture_bones),
                              prepare_humanoid(zeggs.skeleton, zeggs_bones, zeggs.skeleton.rest_pose()));
  const Clip result = retargeter.retarget(gesture);
  EXPECT_LT(test::worst_direction_error(gesture, gesture_bones, result, zeggs_bones, retargeter.basis()),
            kDirectionToleranceDegrees);
  EXPECT_LT(hips_height_ratio_error(gesture, gesture_bones, result, zeggs_bones, retargeter), 1e-9);
  // Both in centimetres with similar legs.
  EXPECT_NEAR(retargeter.root_scale(), 1.0, 0.1);
  // And it is a valid ZEGGS-skeleton BVH.
  const Clip back = parse_bvh(format_bvh(result), "bandai_on_zeggs.bvh");
  EXPECT_EQ(back.skeleton.size(), 75);
  EXPECT_EQ(back.frame_count(), gesture.frame_count());
}

}  // namespace
}  // namespace orate::motion
