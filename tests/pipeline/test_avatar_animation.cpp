// A performance on an avatar (the shared brunette-t.glb): the face through its morph targets and
// eye bones, the ZEGGS mocap retargeted onto its skeleton, and the animated GLB written back.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <numbers>

#include "../body/body_test_support.hpp"
#include "../motion/motion_test_support.hpp"
#include "orate/avatar/animation_export.hpp"
#include "orate/avatar/posing.hpp"
#include "orate/core/file.hpp"
#include "orate/face/eyes.hpp"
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
// Gaze angles of the posed eyes against the face track's (degrees): float rounding.
constexpr double kGazeToleranceDegrees = 0.01;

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

using face::BlendShape;

// Frames of gaze: 0 at the camera; 1 both eyes fully to the subject's right (the left eye in, the
// right eye out); 2 half down; 3 half to the subject's left and half up.
Performance gaze_performance() {
  Performance p;
  p.face = face::FaceTrack::neutral(30.0, 4);
  p.face.set(1, BlendShape::eyeLookInLeft, 1.0f);
  p.face.set(1, BlendShape::eyeLookOutRight, 1.0f);
  for (BlendShape s : {BlendShape::eyeLookDownLeft, BlendShape::eyeLookDownRight})
    p.face.set(2, s, 0.5f);
  for (BlendShape s : {BlendShape::eyeLookOutLeft, BlendShape::eyeLookInRight,
                       BlendShape::eyeLookUpLeft, BlendShape::eyeLookUpRight})
    p.face.set(3, s, 0.5f);
  return p;
}
// The gaze's yaw (> 0 towards the subject's right, -X) and pitch (> 0 down) of each frame, in
// degrees, the same for both eyes.
constexpr double kRadiansToDegrees = 180.0 / std::numbers::pi;
constexpr double kYaw = face::kEyeYawRadians * kRadiansToDegrees;
constexpr double kPitch = face::kEyePitchRadians * kRadiansToDegrees;
constexpr std::array<std::array<double, 2>, 4> kGaze{
    {{0.0, 0.0}, {kYaw, 0.0}, {0.0, 0.5 * kPitch}, {-0.5 * kYaw, -0.5 * kPitch}}};

// Yaw and pitch (degrees) of a world direction, the avatar facing +Z.
std::array<double, 2> yaw_pitch_of(const Eigen::Vector3f& direction) {
  const Eigen::Vector3d d = direction.cast<double>().normalized();
  return {std::atan2(-d.x(), d.z()) * kRadiansToDegrees, std::asin(-d.y()) * kRadiansToDegrees};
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

TEST_F(AvatarAnimation, EyeBonesFollowTheGaze) {
  const int eyes[] = {avatar_.humanoid.left_eye, avatar_.humanoid.right_eye};
  ASSERT_GE(eyes[0], 0);
  ASSERT_GE(eyes[1], 0);
  const avatar::AvatarAnimation animation = avatar_animation(gaze_performance(), avatar_);
  const auto rest = avatar_.rest_world_transforms();
  for (const int eye : eyes) {
    ASSERT_EQ(std::count_if(animation.nodes.begin(), animation.nodes.end(),
                            [&](const avatar::NodeTrack& t) { return t.node == eye; }),
              1);
    // The eye's forward axis: world +Z at rest, in the eye's own frame.
    const Eigen::Vector3f forward = rest[u(eye)].linear().inverse() * Eigen::Vector3f::UnitZ();
    const auto posed_forward = [&](int f) -> Eigen::Vector3f {
      return avatar::frame_of(avatar_, animation, f).world[u(eye)].linear() * forward;
    };
    for (int f = 0; f < 4; ++f) {
      const auto [yaw, pitch] = yaw_pitch_of(posed_forward(f));
      std::printf("%s frame %d: yaw %.3f pitch %.3f degrees (expected %.3f %.3f)\n",
                  avatar_.nodes[u(eye)].name.c_str(), f, yaw, pitch, kGaze[u(f)][0],
                  kGaze[u(f)][1]);
      EXPECT_NEAR(yaw, kGaze[u(f)][0], kGazeToleranceDegrees) << "frame " << f;
      EXPECT_NEAR(pitch, kGaze[u(f)][1], kGazeToleranceDegrees) << "frame " << f;
    }
    // To the subject's right is towards -X; down is towards -Y; no gaze is the rest rotation.
    EXPECT_LT(posed_forward(1).x(), -0.5f);
    EXPECT_LT(posed_forward(2).y(), -0.2f);
    EXPECT_LT(avatar::frame_of(avatar_, animation, 0)
                  .nodes[u(eye)]
                  .rotation.angularDistance(avatar_.nodes[u(eye)].rotation),
              1e-6f);
  }
}

TEST_F(AvatarAnimation, EyesTurnWithinTheMovingHead) {
  // The gaze with the ZEGGS body: seen from the head, each eye turns as it does at rest.
  Performance moving = gaze_performance();
  moving.body = BodyPerformance{};
  moving.body->clip = take_;
  const avatar::AvatarAnimation still = avatar_animation(gaze_performance(), avatar_);
  const avatar::AvatarAnimation animation = avatar_animation(moving, avatar_);
  const int head = avatar_.humanoid.require(motion::Bone::head);
  for (const int eye : {avatar_.humanoid.left_eye, avatar_.humanoid.right_eye})
    for (int f = 0; f < 4; ++f) {
      const auto at_rest = avatar::frame_of(avatar_, still, f).world;
      const auto posed = avatar::frame_of(avatar_, animation, f).world;
      const auto in_head = [&](const std::vector<Eigen::Affine3f>& world) -> Eigen::Matrix3f {
        return world[u(head)].rotation().transpose() * world[u(eye)].rotation();
      };
      ASSERT_GT((posed[u(head)].rotation() - at_rest[u(head)].rotation()).norm(), 0.05f)
          << "the head should move in frame " << f;
      EXPECT_LT((in_head(posed) - in_head(at_rest)).norm(), 1e-4f) << "frame " << f;
    }
}

TEST_F(AvatarAnimation, EyeballsTurnOnceAndEyelessAvatarsKeepTheirGazeTargets) {
  // Ready Player Me's eye meshes have eyeLook* targets of their own, which turn the eyeballs
  // about 22 degrees: with the eye bones turning them, those stay at rest, while the head mesh's
  // (the lids following the gaze) are driven.
  const auto weight_of = [](const avatar::Avatar& avatar, const avatar::AvatarAnimation& animation,
                            const std::string& mesh_name, int frame) {
    const auto refs = avatar.morph_targets_named("eyeLookInLeft");
    const auto ref = std::find_if(refs.begin(), refs.end(), [&](const avatar::MorphTargetRef& r) {
      return avatar.meshes[u(r.mesh)].name == mesh_name;
    });
    if (ref == refs.end()) {
      ADD_FAILURE() << mesh_name << " has no eyeLookInLeft";
      return NAN;
    }
    return avatar::frame_of(avatar, animation, frame).weights[u(ref->mesh)][u(ref->target)];
  };
  const avatar::AvatarAnimation animation = avatar_animation(gaze_performance(), avatar_);
  EXPECT_FLOAT_EQ(weight_of(avatar_, animation, "EyeLeft", 1), 0.0f);
  EXPECT_FLOAT_EQ(weight_of(avatar_, animation, "Wolf3D_Head", 1), 1.0f);
  // The pupil (the eye mesh's front-most vertex) turns about the eye's centre by the gaze's yaw,
  // not by the bone's and the target's together.
  std::size_t eye_mesh = 0;
  while (avatar_.meshes[eye_mesh].name != "EyeLeft") ++eye_mesh;
  std::vector<avatar::PosedMesh> at_rest, turned;
  avatar::pose_meshes(avatar_, avatar::frame_of(avatar_, animation, 0), at_rest);
  avatar::pose_meshes(avatar_, avatar::frame_of(avatar_, animation, 1), turned);
  const auto& before = at_rest[eye_mesh].primitives[0].positions;
  const auto pupil = static_cast<std::size_t>(
      std::max_element(before.begin(), before.end(),
                       [](const avatar::Vec3& a, const avatar::Vec3& b) { return a.z() < b.z(); }) -
      before.begin());
  const Eigen::Vector3f centre =
      avatar_.rest_world_transforms()[u(avatar_.humanoid.left_eye)].translation();
  const double turn = yaw_pitch_of(turned[eye_mesh].primitives[0].positions[pupil] - centre)[0] -
                      yaw_pitch_of(before[pupil] - centre)[0];
  std::printf("left pupil turned %.3f degrees to the subject's right for a gaze of %.3f\n", turn,
              kYaw);
  EXPECT_NEAR(turn, kYaw, kGazeToleranceDegrees);

  // Without eye bones: no eye tracks, and the eye meshes' gaze targets are driven as before.
  avatar::Avatar eyeless = avatar_;
  eyeless.humanoid.left_eye = eyeless.humanoid.right_eye = -1;
  const avatar::AvatarAnimation on_eyeless = avatar_animation(gaze_performance(), eyeless);
  EXPECT_TRUE(on_eyeless.nodes.empty());
  EXPECT_FLOAT_EQ(weight_of(eyeless, on_eyeless, "EyeLeft", 1), 1.0f);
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
