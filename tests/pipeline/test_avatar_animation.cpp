// A performance on an avatar (the shared brunette-t.glb): the face through its morph targets, the
// ZEGGS mocap retargeted onto its skeleton, and the animated GLB written back.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <nlohmann/json.hpp>

#include "../body/body_test_support.hpp"
#include "../motion/motion_test_support.hpp"
#include "orate/avatar/animation_export.hpp"
#include "orate/avatar/posing.hpp"
#include "orate/core/file.hpp"
#include "orate/motion/bvh.hpp"
#include "orate/motion/clip.hpp"
#include "orate/motion/retarget.hpp"
#include "orate/pipeline/avatar_animation.hpp"
#include "test_data.hpp"

namespace orate::pipeline {
namespace {

using ::testing::HasSubstr;

constexpr const char* kAvatar = "avatars/brunette-t.glb";
constexpr const char* kZeggs = "mocap/zeggs/067_Speech_2_x_1_0.bvh";
constexpr int kFrames = 120;
// Bone directions of the exported animation against the mocap's (degrees): the retarget's own
// tolerance (tests/motion) plus float storage.
constexpr double kDirectionToleranceDegrees = 1.0;
constexpr float kWorldTolerance = 1e-4f;
// A vertex bound to a hand lies within this of the hand joint (metres): the hand's size.
constexpr float kHandReach = 0.2f;

std::size_t u(int i) { return static_cast<std::size_t>(i); }

Performance performance_with(const motion::Clip& body, int frames) {
  Performance p;
  p.face = face::FaceTrack::neutral(30.0, frames);
  for (int f = 0; f < frames; ++f)
    p.face.set(f, face::BlendShape::jawOpen, static_cast<float>(f % 30) / 30.0f);
  p.body = BodyPerformance{};
  p.body->clip = body;
  return p;
}

class AvatarAnimation : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto avatar_path = orate::test::data_file(kAvatar);
    const auto zeggs = orate::test::data_file(kZeggs);
    if (avatar_path.empty() || zeggs.empty()) GTEST_SKIP() << "shared data not available";
    avatar_ = avatar::load_avatar(avatar_path);
    take_ = motion::slice(motion::read_bvh(zeggs), 0, kFrames);
  }
  avatar::Avatar avatar_;
  motion::Clip take_;
};

TEST_F(AvatarAnimation, SkeletonIsTheAvatarsRestPose) {
  const avatar::AvatarSkeleton rig = avatar::avatar_skeleton(avatar_);
  EXPECT_TRUE(motion::missing_required_bones(rig.bones).empty());
  const auto world = motion::forward_kinematics(rig.skeleton, rig.rest);
  const auto rest = avatar_.rest_world_transforms();
  for (int j = 0; j < rig.skeleton.size(); ++j)
    EXPECT_LT((world[u(j)].position.cast<float>() - rest[u(rig.node_of_joint[u(j)])].translation()).norm(),
              kWorldTolerance)
        << rig.skeleton.joint(j).name;
}

TEST_F(AvatarAnimation, BodyFollowsTheMocapAndTheFaceDrivesTheMorphTargets) {
  const avatar::AvatarAnimation animation = avatar_animation(performance_with(take_, kFrames), avatar_);
  EXPECT_EQ(animation.frames, kFrames);
  // The exported node rotations, applied to the avatar's own nodes, point every limb as the
  // mocap does (after the retarget's change of axes).
  const avatar::AvatarSkeleton rig = avatar::avatar_skeleton(avatar_);
  const motion::BoneMap bones = motion::map_bones(take_.skeleton);
  const motion::Retargeter retargeter(motion::prepare_humanoid(take_, bones),
                                      motion::prepare_humanoid(rig.skeleton, rig.bones, rig.rest));
  double worst = 0.0;
  for (int f = 0; f < kFrames; f += 7) {
    const auto source = motion::forward_kinematics(take_.skeleton, take_.frames[u(f)]);
    const auto world = avatar::frame_of(avatar_, animation, f).world;
    for (const auto& pair : motion::test::kLimbBones) {
      const Eigen::Vector3f target = world[u(avatar_.humanoid.require(pair.to))].translation() -
                                     world[u(avatar_.humanoid.require(pair.from))].translation();
      worst = std::max(worst, motion::test::angle_degrees(
                                  retargeter.basis() * motion::test::bone_direction(source, bones, pair),
                                  target.cast<double>()));
    }
  }
  std::printf("worst limb direction error on the avatar: %.3g degrees\n", worst);
  EXPECT_LT(worst, kDirectionToleranceDegrees);
  // Feet stay on the floor: the lower foot near its rest height.
  const auto rest = avatar_.rest_world_transforms();
  const int left = avatar_.humanoid.require(motion::Bone::left_foot);
  const int right = avatar_.humanoid.require(motion::Bone::right_foot);
  const float rest_height = std::min(rest[u(left)].translation().y(), rest[u(right)].translation().y());
  for (int f = 0; f < kFrames; f += 10) {
    const auto world = avatar::frame_of(avatar_, animation, f).world;
    EXPECT_NEAR(std::min(world[u(left)].translation().y(), world[u(right)].translation().y()), rest_height, 0.05f)
        << "frame " << f;
  }
  // Skinned on the avatar, the vertices bound mostly to a hand stay around that hand.
  std::vector<avatar::PosedMesh> meshes;
  for (int f = 0; f < kFrames; f += 30) {
    const avatar::AvatarFrame frame = avatar::frame_of(avatar_, animation, f);
    avatar::pose_meshes(avatar_, frame, meshes);
    for (const motion::Bone bone : {motion::Bone::left_hand, motion::Bone::right_hand}) {
      const int hand = avatar_.humanoid.require(bone);
      const Eigen::Vector3f at = frame.world[u(hand)].translation();
      int bound = 0;
      for (std::size_t m = 0; m < avatar_.meshes.size(); ++m) {
        const avatar::Mesh& mesh = avatar_.meshes[m];
        if (mesh.skin < 0) continue;
        const auto& joints = avatar_.skins[u(mesh.skin)].joints;
        for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
          const auto& primitive = mesh.primitives[p];
          for (std::size_t v = 0; v < primitive.vertex_count(); ++v) {
            if (primitive.joints.empty()) break;
            const int k = static_cast<int>(std::max_element(primitive.weights[v].data(), primitive.weights[v].data() + 4) -
                                           primitive.weights[v].data());
            if (primitive.weights[v][k] < 0.9f || joints[primitive.joints[v][u(k)]] != hand) continue;
            ++bound;
            EXPECT_LT((meshes[m].primitives[p].positions[v] - at).norm(), kHandReach) << "frame " << f;
          }
        }
      }
      EXPECT_GT(bound, 0);
    }
  }
  // The face: a weight track per mesh with targets; jawOpen drives the target of that name.
  ASSERT_FALSE(animation.weights.empty());
  const auto jaw = avatar_.morph_targets_named("jawOpen");
  ASSERT_FALSE(jaw.empty());
  const avatar::Mesh& mesh = avatar_.meshes[u(jaw.front().mesh)];
  const auto track = std::find_if(animation.weights.begin(), animation.weights.end(),
                                  [&](const avatar::WeightTrack& t) { return t.node == mesh.node; });
  ASSERT_NE(track, animation.weights.end());
  for (int f = 0; f < kFrames; ++f)
    EXPECT_FLOAT_EQ(track->weights[u(f) * u(track->targets) + u(jaw.front().target)],
                    static_cast<float>(f % 30) / 30.0f);
}

TEST_F(AvatarAnimation, GlbHoldsOneAnimationAndBadInputIsAClearError) {
  const auto dir = orate::test::temp_dir("avatar-animation");
  const avatar::AvatarAnimation animation = avatar_animation(performance_with(take_, kFrames), avatar_);
  const auto out = dir / "out.glb";
  avatar::write_animated_glb(avatar_, animation, out);
  const avatar::Avatar back = avatar::load_avatar(out);
  EXPECT_EQ(back.nodes.size(), avatar_.nodes.size());
  EXPECT_EQ(back.meshes.size(), avatar_.meshes.size());
  const std::string bytes = read_text_file(out, std::size_t{1} << 28);
  std::uint32_t json_length = 0;
  std::memcpy(&json_length, bytes.data() + 12, 4);
  const auto json = nlohmann::json::parse(bytes.substr(20, json_length));
  ASSERT_EQ(json["animations"].size(), 1u);
  EXPECT_EQ(json["animations"][0]["channels"].size(), animation.nodes.size() + 1 + animation.weights.size());
  const auto& input = json["accessors"][json["animations"][0]["samplers"][0]["input"].get<std::size_t>()];
  EXPECT_NEAR(input["max"][0].get<double>(), (kFrames - 1) / 30.0, 1e-6);

  const auto error_of = [&](const avatar::AvatarAnimation& a, const std::filesystem::path& to) {
    return body::test::error_of([&] { avatar::write_animated_glb(avatar_, a, to); });
  };
  avatar::AvatarAnimation bad = animation;
  bad.nodes.front().node = 100000;
  EXPECT_THAT(error_of(bad, dir / "bad.glb"), HasSubstr("names node 100000"));
  bad = animation;
  bad.nodes.front().rotations.pop_back();
  EXPECT_THAT(error_of(bad, dir / "bad.glb"), HasSubstr("rotations for 120 frames"));
  bad = animation;
  bad.weights.front().targets = 3;
  EXPECT_THAT(error_of(bad, dir / "bad.glb"), HasSubstr("has 3 targets, its mesh 67"));
  bad = animation;
  bad.weights.front().weights[5] = NAN;
  EXPECT_THAT(error_of(bad, dir / "bad.glb"), HasSubstr("non-finite"));
  bad = animation;
  bad.fps = 0.0;
  EXPECT_THAT(error_of(bad, dir / "bad.glb"), HasSubstr("fps 0"));
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.glb"));
  EXPECT_THAT(error_of(animation, dir / "missing" / "out.glb"), HasSubstr("missing"));
  // An avatar file that is not a binary glTF.
  avatar::Avatar text = avatar_;
  text.source = (dir / "avatar.gltf").string();
  write_text_file(text.source, "{\"asset\": {\"version\": \"2.0\"}}");
  EXPECT_THAT(body::test::error_of([&] { avatar::write_animated_glb(text, animation, dir / "t.glb"); }),
              HasSubstr("not a binary glTF"));
  // A body on an avatar with no humanoid bones.
  avatar::Avatar boneless = avatar_;
  boneless.humanoid = avatar::Humanoid{};
  EXPECT_THAT(body::test::error_of([&] { avatar_animation(performance_with(take_, kFrames), boneless); }),
              HasSubstr("no humanoid bones"));
}

}  // namespace
}  // namespace orate::pipeline
