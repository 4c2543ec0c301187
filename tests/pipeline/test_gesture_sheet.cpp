// Gestures that read from the camera (issue 18, item 2): each semantic gesture of the built-in
// library at its stroke, on the built-in avatar, the Ready Player Me one (shared data), and the
// built-in one in other proportions (taller; a VRoid-like big head and long legs), from the upper
// and full shots framed as a video of it is: points off the line of sight, self and thanks on the
// chest, counting palms to the camera, raised hands in frame. Also read_pose's criteria on poses
// built by hand, and the sheet's PNG.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <cstdio>

#include "orate/avatar/avatar.hpp"
#include "orate/body/readability.hpp"
#include "orate/motion/default_skeleton.hpp"
#include "orate/pipeline/avatar_animation.hpp"
#include "orate/pipeline/default_avatar.hpp"
#include "orate/pipeline/default_motion_database.hpp"
#include "orate/pipeline/gesture_sheet.hpp"
#include "orate/render/image.hpp"
#include "test_data.hpp"

namespace orate::pipeline {
namespace {

using motion::Bone;
using text::SemanticKind;

// The built-in avatar with its bones' rest offsets scaled: `legs` below the hips, `trunk` from
// the hips to the head, `arms` from the shoulders out, and the head `head` times its size. The
// skin follows the bones, so the figure and its bounds change with them.
avatar::Avatar reproportioned(float legs, float trunk, float arms, float head) {
  avatar::Avatar a = load_default_avatar();
  const auto scale_below = [&](Bone bone, float factor) {
    const auto root = a.humanoid.find(bone);
    if (!root) return;
    std::vector<int> stack(a.nodes[static_cast<std::size_t>(*root)].children);
    while (!stack.empty()) {
      const int n = stack.back();
      stack.pop_back();
      a.nodes[static_cast<std::size_t>(n)].translation *= factor;
      for (const int c : a.nodes[static_cast<std::size_t>(n)].children) stack.push_back(c);
    }
  };
  for (const Bone b : {Bone::left_upper_leg, Bone::right_upper_leg}) scale_below(b, legs);
  // The hips stand higher on longer legs.
  a.nodes[static_cast<std::size_t>(a.humanoid.require(Bone::hips))].translation.y() *= legs;
  for (const Bone b : {Bone::spine, Bone::chest, Bone::upper_chest, Bone::neck, Bone::head})
    if (const auto n = a.humanoid.find(b)) a.nodes[static_cast<std::size_t>(*n)].translation *= trunk;
  for (const Bone b : {Bone::left_shoulder, Bone::right_shoulder}) scale_below(b, arms);
  a.nodes[static_cast<std::size_t>(a.humanoid.require(Bone::head))].scale *= head;
  a.source = fmt::format("built-in x legs {} trunk {} arms {} head {}", legs, trunk, arms, head);
  return a;
}

void expect_all_read(const avatar::Avatar& a, const std::string& name) {
  const body::GestureLibrary library = builtin_gesture_library();
  for (const render::Shot shot : {render::Shot::upper, render::Shot::full}) {
    const auto readings = read_gestures(a, library, shot, 16.0 / 9.0, true);
    ASSERT_GE(readings.size(), 2u * text::kSemanticKindCount);
    for (const GestureReading& g : readings)
      for (const std::string& failure : g.reading.failures)
        ADD_FAILURE() << name << ", " << render::to_string(shot) << " shot, " << g.gesture
                      << (g.brisk ? " (brisk)" : "") << ": " << failure;
  }
}

TEST(GestureReadability, BuiltInAvatar) { expect_all_read(load_default_avatar(), "built-in"); }

TEST(GestureReadability, TallerAvatar) {
  expect_all_read(reproportioned(1.25f, 1.15f, 1.15f, 1.0f), "taller");
}

TEST(GestureReadability, VroidLikeAvatar) {
  expect_all_read(reproportioned(1.2f, 0.9f, 0.95f, 1.35f), "VRoid-like");
}

TEST(GestureReadability, ReadyPlayerMeAvatar) {
  const auto path = test::data_file("avatars/brunette-t.glb");
  if (path.empty()) GTEST_SKIP() << "shared data not available";
  expect_all_read(avatar::load_avatar(path), "Ready Player Me");
}

// A right arm held out from a figure facing +Z, seen by a camera on the +Z axis 3 m away.
struct Figure {
  body::BonePositions at;
  body::View view;
  Figure(const motion::Vec3& wrist, const motion::Vec3& finger_direction, bool palm_to_camera) {
    const auto set = [&](Bone b, const motion::Vec3& p) { at[static_cast<std::size_t>(b)] = p; };
    set(Bone::hips, {0, 1.0, 0});
    set(Bone::neck, {0, 1.5, 0});
    set(Bone::left_upper_arm, {0.18, 1.45, 0});
    set(Bone::right_upper_arm, {-0.18, 1.45, 0});
    for (const bool left : {true, false}) {
      const double s = left ? 1.0 : -1.0;
      const motion::Vec3 w = left ? motion::Vec3(0.2, 0.9, 0.05) : wrist;
      const motion::Vec3 d = left ? motion::Vec3(0, -1, 0) : finger_direction.normalized();
      // Across the hand: index towards the thumb side; the palm faces the camera or away.
      const motion::Vec3 across = d.cross(motion::Vec3::UnitZ()).normalized() *
                                  (palm_to_camera || left ? 1.0 : -1.0) * s * -1.0;
      set(left ? Bone::left_lower_arm : Bone::right_lower_arm, w - 0.25 * d);
      set(left ? Bone::left_hand : Bone::right_hand, w);
      set(left ? Bone::left_index_proximal : Bone::right_index_proximal, w + 0.08 * d + 0.02 * across);
      set(left ? Bone::left_index_distal : Bone::right_index_distal, w + 0.14 * d + 0.02 * across);
      set(left ? Bone::left_little_proximal : Bone::right_little_proximal, w + 0.07 * d - 0.03 * across);
    }
    // A camera 3 m in front at chest height, 27 degrees vertical field, 16:9.
    view = body::View::looking({0, 1.3, 3.0}, {0, 1.3, 0}, motion::Vec3::UnitY(), 27.0, 16.0 / 9.0);
  }
};

TEST(ReadPose, PointIntoTheLensMisses) {
  const Figure into({-0.1, 1.3, 0.5}, {0, 0, 1}, false);
  const body::Readability r = body::read_pose(SemanticKind::you, body::Side::right, into.at, into.view);
  EXPECT_LT(r.forearm_angle, 10.0);
  EXPECT_EQ(r.failures.size(), 2u);  // forearm and finger
  const Figure across({-0.3, 1.3, 0.3}, {-1, 0, 1}, false);
  EXPECT_TRUE(body::read_pose(SemanticKind::you, body::Side::right, across.at, across.view).failures.empty());
}

TEST(ReadPose, ThanksOnTheChestNotTheBelly) {
  const Figure chest({0.02, 1.38, 0.12}, {1, 0.3, 0}, false);
  const body::Readability on = body::read_pose(SemanticKind::thanks, body::Side::right, chest.at, chest.view);
  EXPECT_TRUE(on.failures.empty()) << on.failures.front();
  EXPECT_GT(on.chest_height, 0.0);
  EXPECT_LT(on.chest_height, 1.0);
  const Figure belly({0.02, 1.05, 0.12}, {1, 0.3, 0}, false);
  const body::Readability low = body::read_pose(SemanticKind::thanks, body::Side::right, belly.at, belly.view);
  ASSERT_EQ(low.failures.size(), 1u);
  EXPECT_NE(low.failures[0].find("below the chest"), std::string::npos) << low.failures[0];
}

TEST(ReadPose, CountingShowsThePalm) {
  const Figure shown({-0.25, 1.4, 0.25}, {0, 1, 0}, true);
  const body::Readability r = body::read_pose(SemanticKind::two, body::Side::right, shown.at, shown.view);
  EXPECT_GT(r.palm_facing, 0.9);
  EXPECT_TRUE(r.failures.empty());
  const Figure back({-0.25, 1.4, 0.25}, {0, 1, 0}, false);
  EXPECT_LT(body::read_pose(SemanticKind::two, body::Side::right, back.at, back.view).palm_facing, -0.9);
}

TEST(ReadPose, RaisedHandOutOfFrame) {
  // 3 m away the frame is 1.44 m high around 1.3 m: a hand at 2.3 m is well above it.
  const Figure up({-0.2, 2.3, 0.1}, {0, 1, 0}, true);
  const body::Readability r = body::read_pose(SemanticKind::up, body::Side::right, up.at, up.view);
  EXPECT_GT(r.out_of_frame, 0.2);
  ASSERT_FALSE(r.failures.empty());
  EXPECT_NE(r.failures[0].find("out of frame"), std::string::npos);
}

TEST(ReadPose, MissingBoneIsAnError) {
  Figure f({-0.2, 1.3, 0.3}, {0, 1, 0}, true);
  f.at[static_cast<std::size_t>(Bone::right_little_proximal)].reset();
  EXPECT_EQ(test::error_of([&] { body::read_pose(SemanticKind::one, body::Side::right, f.at, f.view); }),
            "readability: the figure has no rightLittleProximal bone");
}

// The default skeleton at rest, then with the right hand turned `degrees` about its forearm.
motion::Clip twisted_hand(double degrees) {
  motion::Clip clip;
  clip.skeleton = motion::default_skeleton();
  const motion::BoneMap bones = motion::map_bones(clip.skeleton);
  const int hand = bones.require(Bone::right_hand);
  motion::Pose pose = clip.skeleton.rest_pose();
  clip.frames.push_back(pose);
  const motion::Vec3 axis = clip.skeleton.joint(hand).offset.normalized();
  pose.rotations[static_cast<std::size_t>(hand)] =
      motion::Quat(Eigen::AngleAxisd(degrees * M_PI / 180.0, axis)) * pose.rotations[static_cast<std::size_t>(hand)];
  clip.frames.push_back(pose);
  return clip;
}

// Degrees a node's world rotation turned from frame 0 to frame 1.
double turned(const avatar::Avatar& a, const avatar::AvatarAnimation& animation, int node) {
  const Eigen::Quaternionf before(avatar::frame_of(a, animation, 0).world[static_cast<std::size_t>(node)].rotation());
  const Eigen::Quaternionf after(avatar::frame_of(a, animation, 1).world[static_cast<std::size_t>(node)].rotation());
  return Eigen::AngleAxisf(after * before.conjugate()).angle() * 180.0 / M_PI;
}

TEST(ForearmTwist, SharedWithTheForearm) {
  const avatar::Avatar a = load_default_avatar();
  const motion::Clip clip = twisted_hand(80.0);
  const avatar::AvatarAnimation animation = body_animation(clip, motion::map_bones(clip.skeleton), a);
  const int forearm = a.humanoid.require(Bone::right_lower_arm), hand = a.humanoid.require(Bone::right_hand);
  EXPECT_NEAR(turned(a, animation, hand), 80.0, 1.0);
  EXPECT_NEAR(turned(a, animation, forearm), 40.0, 1.0);
  // Turned about its own axis, the forearm leaves the wrist where it was.
  EXPECT_LT((avatar::frame_of(a, animation, 1).world[static_cast<std::size_t>(hand)].translation() -
             avatar::frame_of(a, animation, 0).world[static_cast<std::size_t>(hand)].translation()).norm(),
            1e-4f);
}

TEST(ForearmTwist, TwistJointsTakeItWhereTheAvatarHasThem) {
  avatar::Avatar a = load_default_avatar();
  const int forearm = a.humanoid.require(Bone::right_lower_arm), hand = a.humanoid.require(Bone::right_hand);
  // A twist joint halfway down the forearm, a sibling of the hand, as Unreal and Character
  // Creator rigs have it.
  avatar::Node twist;
  twist.name = "RightForeArmTwist";
  twist.parent = forearm;
  twist.translation = a.nodes[static_cast<std::size_t>(hand)].translation / 2.0f;
  const int node = static_cast<int>(a.nodes.size());
  a.nodes.push_back(twist);
  a.nodes[static_cast<std::size_t>(forearm)].children.push_back(node);
  const auto rest = a.rest_world_transforms();
  a.skins[0].joints.push_back(node);
  a.skins[0].inverse_bind_matrices.push_back(rest[static_cast<std::size_t>(node)].matrix().inverse());
  const motion::Clip clip = twisted_hand(80.0);
  const avatar::AvatarAnimation animation = body_animation(clip, motion::map_bones(clip.skeleton), a);
  EXPECT_NEAR(turned(a, animation, hand), 80.0, 1.0);
  EXPECT_NEAR(turned(a, animation, node), 40.0, 1.0);
  EXPECT_NEAR(turned(a, animation, forearm), 0.0, 1.0);
}

// The built-in avatar with one node turned `degrees` about world X from its rest.
double stretch_with_turned(Bone bone, double degrees) {
  const avatar::Avatar a = load_default_avatar();
  std::vector<avatar::PosedMesh> rest, posed;
  avatar::pose_meshes(a, avatar::rest_frame(a), rest);
  avatar::AvatarFrame frame = avatar::rest_frame(a);
  auto& node = frame.nodes[static_cast<std::size_t>(a.humanoid.require(bone))];
  node.rotation = (node.rotation * Eigen::Quaternionf(Eigen::AngleAxisf(
                                       static_cast<float>(degrees * M_PI / 180.0), Eigen::Vector3f::UnitX())))
                      .normalized();
  frame.world = avatar::world_transforms(frame.nodes);
  avatar::pose_meshes(a, frame, posed);
  return avatar::arm_skin_stretch(a, rest, posed).ratio;
}

TEST(SkinStretch, MeasuresTheForearmsAndWristsOnly) {
  EXPECT_DOUBLE_EQ(stretch_with_turned(Bone::right_hand, 0.0), 1.0);
  EXPECT_GT(stretch_with_turned(Bone::right_hand, 80.0), 1.2);        // a wrist bent hard
  EXPECT_LT(stretch_with_turned(Bone::right_lower_leg, 80.0), 1.001);  // a knee is not an arm
}

TEST(GestureSheet, WritesOneTilePerKind) {
  const auto dir = test::temp_dir("gesture-sheet");
  render::RenderOptions options;
  options.width = 160;
  options.height = 90;
  render_gesture_sheet(load_default_avatar(), builtin_gesture_library(), options, 6, dir / "sheet.png");
  const render::Image image = render::load_image(dir / "sheet.png");
  EXPECT_EQ(image.width, 6 * 160);
  EXPECT_GE(image.height, 4 * 90);
}

}  // namespace
}  // namespace orate::pipeline
