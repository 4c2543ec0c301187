#include <gtest/gtest.h>

#include <set>
#include <string>

#include "orate/core/error.hpp"
#include "orate/face/arkit.hpp"
#include "orate/face/face_track.hpp"

namespace orate::face {
namespace {

TEST(Arkit, FiftyTwoUniqueNamesInCanonicalOrder) {
  auto shapes = all_blend_shapes();
  ASSERT_EQ(shapes.size(), 52u);
  std::set<std::string> names;
  for (BlendShape s : shapes) names.insert(std::string(name(s)));
  EXPECT_EQ(names.size(), 52u);
  EXPECT_EQ(name(shapes.front()), "eyeBlinkLeft");
  EXPECT_EQ(name(shapes.back()), "tongueOut");
  // Spot checks against the Live Link Face CSV header order.
  EXPECT_EQ(index(BlendShape::eyeBlinkRight), 7);
  EXPECT_EQ(index(BlendShape::jawForward), 14);
  EXPECT_EQ(index(BlendShape::jawOpen), 17);
  EXPECT_EQ(index(BlendShape::mouthClose), 18);
  EXPECT_EQ(index(BlendShape::browDownLeft), 41);
  EXPECT_EQ(index(BlendShape::cheekPuff), 46);
  EXPECT_EQ(index(BlendShape::noseSneerLeft), 49);
}

TEST(Arkit, LookupIgnoresCase) {
  EXPECT_EQ(find_blend_shape("jawOpen"), BlendShape::jawOpen);
  EXPECT_EQ(find_blend_shape("JawOpen"), BlendShape::jawOpen);
  EXPECT_EQ(find_blend_shape("MOUTHSMILELEFT"), BlendShape::mouthSmileLeft);
  EXPECT_FALSE(find_blend_shape("jawOpened").has_value());
  EXPECT_FALSE(find_blend_shape("").has_value());
  for (BlendShape s : all_blend_shapes()) {
    EXPECT_EQ(find_blend_shape(name(s)), s);
    EXPECT_EQ(find_blend_shape(livelink_name(s)), s);
  }
  EXPECT_EQ(livelink_name(BlendShape::eyeBlinkLeft), "EyeBlinkLeft");
}

TEST(Arkit, GroupsPartitionTheRig) {
  std::size_t total = 0;
  for (int g = 0; g < kShapeGroupCount; ++g) {
    auto group = static_cast<ShapeGroup>(g);
    for (BlendShape s : blend_shapes_in(group)) EXPECT_EQ(group_of(s), group) << name(s);
    total += blend_shapes_in(group).size();
  }
  EXPECT_EQ(total, 52u);
  EXPECT_EQ(blend_shapes_in(ShapeGroup::eyes).size(), 14u);
  EXPECT_EQ(blend_shapes_in(ShapeGroup::jaw).size(), 4u);
  EXPECT_EQ(blend_shapes_in(ShapeGroup::mouth).size(), 23u);
  EXPECT_EQ(blend_shapes_in(ShapeGroup::brows).size(), 5u);
  EXPECT_EQ(blend_shapes_in(ShapeGroup::cheeks).size(), 3u);
  EXPECT_EQ(blend_shapes_in(ShapeGroup::nose).size(), 2u);
  EXPECT_EQ(blend_shapes_in(ShapeGroup::tongue).size(), 1u);
  EXPECT_EQ(to_string(ShapeGroup::brows), "brows");
  EXPECT_TRUE(is_lip_sync_channel(BlendShape::tongueOut));
  EXPECT_TRUE(is_lip_sync_channel(BlendShape::jawOpen));
  EXPECT_FALSE(is_lip_sync_channel(BlendShape::eyeBlinkLeft));
  EXPECT_FALSE(is_lip_sync_channel(BlendShape::cheekPuff));
}

TEST(Arkit, RotationsInLiveLinkOrder) {
  ASSERT_EQ(all_rotations().size(), 9u);
  EXPECT_EQ(livelink_name(Rotation::headYaw), "HeadYaw");
  EXPECT_EQ(livelink_name(Rotation::rightEyeRoll), "RightEyeRoll");
  EXPECT_EQ(find_rotation("lefteyepitch"), Rotation::leftEyePitch);
  EXPECT_FALSE(find_rotation("HeadTilt").has_value());
}

TEST(Arkit, IndexOutOfRangeIsRefused) {
  EXPECT_EQ(blend_shape_at(17), BlendShape::jawOpen);
  EXPECT_THROW(blend_shape_at(52), Error);
  EXPECT_THROW(blend_shape_at(-1), Error);
}

TEST(FaceTrack, NeutralSampleAndCheck) {
  constexpr float kTolerance = 1e-6f;
  auto track = FaceTrack::neutral(30.0, 4);
  EXPECT_EQ(track.weights.size(), 4u * 52u);
  EXPECT_FALSE(track.has_rotations());
  track.set(1, BlendShape::jawOpen, 0.2f);
  track.set(2, BlendShape::jawOpen, 0.6f);
  EXPECT_NEAR(track.sample(BlendShape::jawOpen, 1.5 / 30.0), 0.4f, kTolerance);
  EXPECT_NEAR(track.sample(BlendShape::jawOpen, -1.0), 0.0f, kTolerance);
  EXPECT_NEAR(track.sample(BlendShape::jawOpen, 10.0), 0.0f, kTolerance);
  EXPECT_EQ(track.curve(BlendShape::jawOpen), (std::vector<float>{0.0f, 0.2f, 0.6f, 0.0f}));
  EXPECT_NO_THROW(check_face_track(track));
  track.set(3, BlendShape::mouthClose, 1.5f);
  try {
    check_face_track(track);
    FAIL() << "a weight above 1 passed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 3, mouthClose"), std::string::npos) << e.what();
  }
  EXPECT_THROW(FaceTrack::neutral(0.0, 3), Error);
  auto with = FaceTrack::neutral(60.0, 2, true, 5.0);
  EXPECT_EQ(with.rotations.size(), 18u);
  EXPECT_DOUBLE_EQ(with.frame_time(1), 5.0 + 1.0 / 60.0);
}

}  // namespace
}  // namespace orate::face
