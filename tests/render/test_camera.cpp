// Shots framed from the real avatar (brunette-t.glb): what each one shows and cuts, the aspect
// range, shot names, moving the camera and following the head.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "orate/avatar/avatar.hpp"
#include "orate/core/error.hpp"
#include "orate/render/camera.hpp"
#include "test_data.hpp"

namespace orate::render {
namespace {

using Vec3 = Eigen::Vector3f;
constexpr int kWidth = 1280, kHeight = 720;
constexpr double kAspect = static_cast<double>(kWidth) / kHeight;

// The avatar without its textures (framing needs only the geometry), loaded once.
const avatar::Avatar* brunette() {
  static const std::optional<avatar::Avatar> loaded = []() -> std::optional<avatar::Avatar> {
    const auto path = test::data_file("avatars/brunette-t.glb");
    if (path.empty()) return std::nullopt;
    avatar::LoadOptions options;
    options.decode_textures = false;
    return avatar::load_avatar(path, options);
  }();
  return loaded ? &*loaded : nullptr;
}

// Points of the avatar at rest that tell what a shot shows.
struct Landmarks {
  Vec3 head_top;   // the top of the bounds above the head bone
  Vec3 head;       // the head bone (the skull's base)
  Vec3 hips;       // the hips bone
  Vec3 toes;       // the bottom of the bounds at its front, below the hips
};

Landmarks landmarks(const avatar::Avatar& avatar) {
  const auto world = avatar.rest_world_transforms();
  const avatar::Bounds bounds = avatar.rest_bounds();
  const Vec3 head = world[static_cast<std::size_t>(avatar.humanoid.require(motion::Bone::head))].translation();
  const Vec3 hips = world[static_cast<std::size_t>(avatar.humanoid.require(motion::Bone::hips))].translation();
  return {Vec3(head.x(), bounds.max.y(), head.z()), head, hips,
          Vec3(hips.x(), bounds.min.y(), bounds.max.z())};
}

// Inside the image with `margin` pixels to spare on every side.
bool inside(const Eigen::Vector2f& p, float margin) {
  return p.x() >= margin && p.x() <= kWidth - margin && p.y() >= margin && p.y() <= kHeight - margin;
}

#define REQUIRE_AVATAR()                                             \
  const avatar::Avatar* avatar_ptr = brunette();                     \
  if (!avatar_ptr) GTEST_SKIP() << "avatars/brunette-t.glb not available"; \
  const avatar::Avatar& avatar = *avatar_ptr

TEST(Camera, FullShotShowsHeadToFeet) {
  REQUIRE_AVATAR();
  const Landmarks l = landmarks(avatar);
  const Camera camera = frame_shot(avatar, Shot::full, kAspect);
  const float margin = 0.01f * kHeight;
  const auto top = camera.project(l.head_top, kWidth, kHeight);
  const auto feet = camera.project(l.toes, kWidth, kHeight);
  EXPECT_TRUE(inside(top, margin)) << top.transpose();
  EXPECT_TRUE(inside(feet, margin)) << feet.transpose();
  EXPECT_TRUE(inside(camera.project(l.hips, kWidth, kHeight), margin));
  // Head to feet fills most of the height: the whole body, not a tiny figure.
  EXPECT_GT(feet.y() - top.y(), 0.8f * kHeight);
  // The floor is the bottom of the bounds.
  EXPECT_FLOAT_EQ(camera.floor_height, avatar.rest_bounds().min.y());
  // Level with the middle of the shot and in front of the avatar (+Z), looking at it.
  EXPECT_GT(camera.position.z(), avatar.rest_bounds().max.z());
}

TEST(Camera, UpperShotShowsHeadAndHipsButNotTheFeet) {
  REQUIRE_AVATAR();
  const Landmarks l = landmarks(avatar);
  const Camera camera = frame_shot(avatar, Shot::upper, kAspect);
  const float margin = 0.01f * kHeight;
  const auto top = camera.project(l.head_top, kWidth, kHeight);
  const auto hips = camera.project(l.hips, kWidth, kHeight);
  EXPECT_TRUE(inside(top, margin)) << top.transpose();
  EXPECT_TRUE(inside(camera.project(l.head, kWidth, kHeight), margin));
  EXPECT_TRUE(inside(hips, margin)) << hips.transpose();
  const auto feet = camera.project(l.toes, kWidth, kHeight);
  EXPECT_GT(feet.y(), static_cast<float>(kHeight)) << "the feet are in the upper shot: " << feet.transpose();
  // Hips near the bottom, head top near the top: the shot is not mostly empty.
  EXPECT_GT(hips.y() - top.y(), 0.7f * kHeight);
}

TEST(Camera, FaceShotShowsTheHeadButNotTheHips) {
  REQUIRE_AVATAR();
  const Landmarks l = landmarks(avatar);
  const Camera camera = frame_shot(avatar, Shot::face, kAspect);
  const float margin = 0.01f * kHeight;
  const auto top = camera.project(l.head_top, kWidth, kHeight);
  const auto head = camera.project(l.head, kWidth, kHeight);
  EXPECT_TRUE(inside(top, margin)) << top.transpose();
  EXPECT_TRUE(inside(head, margin)) << head.transpose();
  EXPECT_GT(camera.project(l.hips, kWidth, kHeight).y(), static_cast<float>(kHeight));
  // The head is big in the frame: the skull's base to the top spans a good part of the height.
  EXPECT_GT(head.y() - top.y(), 0.4f * kHeight);
  // Centred horizontally on the avatar.
  EXPECT_NEAR(head.x(), kWidth / 2.0f, 0.05f * kWidth);
}

TEST(Camera, ShotsFrameTallAndWideImagesToo) {
  REQUIRE_AVATAR();
  const Landmarks l = landmarks(avatar);
  for (const double aspect : {9.0 / 16.0, 1.0, 21.0 / 9.0}) {
    const int height = 720, width = static_cast<int>(std::lround(height * aspect));
    for (const Shot shot : {Shot::full, Shot::upper, Shot::face}) {
      const Camera camera = frame_shot(avatar, shot, aspect);
      const auto top = camera.project(l.head_top, width, height);
      EXPECT_GT(top.y(), 0.0f) << to_string(shot) << " at aspect " << aspect;
      EXPECT_GT(top.x(), 0.0f);
      EXPECT_LT(top.x(), static_cast<float>(width));
    }
  }
}

TEST(Camera, AspectOutOfRangeThrows) {
  REQUIRE_AVATAR();
  for (const double aspect : {0.0, -1.0, 0.05, 10.0, 50.0, std::nan("")})
    EXPECT_THROW(frame_shot(avatar, Shot::upper, aspect), Error) << aspect;
  EXPECT_NO_THROW(frame_shot(avatar, Shot::upper, 0.5));
  EXPECT_NO_THROW(frame_shot(avatar, Shot::upper, 2.0));
  EXPECT_NE(test::error_of([&] { frame_shot(avatar, Shot::face, 20.0); }).find("aspect"),
            std::string::npos);
}

TEST(Camera, AvatarWithoutHumanoidBonesThrows) {
  avatar::Avatar empty;
  EXPECT_THROW(frame_shot(empty, Shot::upper, kAspect), Error);
}

TEST(Camera, ShotNamesRoundTrip) {
  for (const Shot shot : {Shot::full, Shot::upper, Shot::face}) {
    const auto named = shot_named(to_string(shot));
    ASSERT_TRUE(named.has_value()) << to_string(shot);
    EXPECT_EQ(*named, shot);
  }
  EXPECT_EQ(to_string(Shot::full), "full");
  EXPECT_EQ(to_string(Shot::upper), "upper");
  EXPECT_EQ(to_string(Shot::face), "face");
  EXPECT_FALSE(shot_named("wide").has_value());
  EXPECT_FALSE(shot_named("").has_value());
  EXPECT_FALSE(shot_named("upper ").has_value());
}

TEST(Camera, ProjectPutsTheTargetInTheMiddleAndUpIsUp) {
  REQUIRE_AVATAR();
  const Camera camera = frame_shot(avatar, Shot::full, kAspect);
  // A point straight ahead of the camera projects to the image centre; +Y goes up the image
  // (smaller pixel y, top-left origin) and +X to the right.
  const Vec3 ahead = camera.position - Vec3(0.0f, 0.0f, 2.0f);
  const auto centre = camera.project(ahead, kWidth, kHeight);
  EXPECT_NEAR(centre.x(), kWidth / 2.0f, 0.5f);
  EXPECT_NEAR(centre.y(), kHeight / 2.0f, 0.5f);
  EXPECT_LT(camera.project(ahead + Vec3(0.0f, 0.1f, 0.0f), kWidth, kHeight).y(), centre.y());
  EXPECT_GT(camera.project(ahead + Vec3(0.1f, 0.0f, 0.0f), kWidth, kHeight).x(), centre.x());
}

TEST(Camera, MovedShiftsProjectionsConsistently) {
  REQUIRE_AVATAR();
  const Landmarks l = landmarks(avatar);
  const Camera camera = frame_shot(avatar, Shot::upper, kAspect);
  for (const Vec3& offset : {Vec3(0.1f, 0.0f, 0.0f), Vec3(0.0f, -0.2f, 0.0f), Vec3(0.05f, 0.03f, -0.1f)}) {
    const Camera moved = camera.moved(offset);
    EXPECT_LT((moved.position - (camera.position + offset)).norm(), 1e-5f);
    EXPECT_TRUE(moved.projection.isApprox(camera.projection));
    EXPECT_TRUE((moved.view.block<3, 3>(0, 0).isApprox(camera.view.block<3, 3>(0, 0))))
        << "moving the camera turned it";
    // A point moved with the camera stays on the same pixel.
    for (const Vec3& p : {l.head_top, l.head, l.hips}) {
      const auto before = camera.project(p, kWidth, kHeight);
      const auto after = moved.project(p + offset, kWidth, kHeight);
      EXPECT_LT((before - after).norm(), 0.05f) << offset.transpose() << ": " << before.transpose()
                                                << " vs " << after.transpose();
    }
  }
  // Moving the camera right and up moves a still point left and down in the image.
  const auto before = camera.project(l.head, kWidth, kHeight);
  const auto after = camera.moved(Vec3(0.1f, 0.1f, 0.0f)).project(l.head, kWidth, kHeight);
  EXPECT_LT(after.x(), before.x() - 1.0f);
  EXPECT_GT(after.y(), before.y() + 1.0f);
}

std::vector<Vec3> constant_heads(const Vec3& rest, const Vec3& offset, int frames) {
  return std::vector<Vec3>(static_cast<std::size_t>(frames), rest + offset);
}

TEST(FollowHead, FullShotStaysStill) {
  const Vec3 rest(0.0f, 1.6f, 0.0f);
  std::vector<Vec3> heads;
  for (int f = 0; f < 60; ++f) heads.push_back(rest + Vec3(0.1f * std::sin(static_cast<float>(f) * 0.2f), 0.05f, 0.02f));
  const auto offsets = follow_head(heads, rest, 30.0, Shot::full);
  ASSERT_EQ(offsets.size(), heads.size());
  for (const Vec3& offset : offsets) EXPECT_EQ(offset, Vec3::Zero());
}

TEST(FollowHead, ConstantOffsetIsFollowedByTheShotsShare) {
  const Vec3 rest(0.0f, 1.6f, 0.1f), offset(0.08f, -0.04f, 0.02f);
  const auto heads = constant_heads(rest, offset, 90);
  const auto face = follow_head(heads, rest, 30.0, Shot::face);
  const auto upper = follow_head(heads, rest, 30.0, Shot::upper);
  ASSERT_EQ(face.size(), heads.size());
  ASSERT_EQ(upper.size(), heads.size());
  for (std::size_t f = 0; f < heads.size(); ++f) {
    EXPECT_LT((face[f] - offset).norm(), 1e-5f) << f;
    EXPECT_LT((upper[f] - 0.5f * offset).norm(), 1e-5f) << f;
  }
  // At rest, nothing moves; no frames, no offsets.
  for (const Vec3& o : follow_head(constant_heads(rest, Vec3::Zero(), 30), rest, 30.0, Shot::face))
    EXPECT_LT(o.norm(), 1e-6f);
  EXPECT_TRUE(follow_head({}, rest, 30.0, Shot::face).empty());
}

TEST(FollowHead, SmoothsWithoutLag) {
  // A symmetric bump of the head to the side (a lean), centred on frame 60 of 121.
  const Vec3 rest(0.0f, 1.6f, 0.0f);
  const int frames = 121, centre = 60;
  std::vector<Vec3> heads;
  for (int f = 0; f < frames; ++f) {
    const float t = static_cast<float>(f - centre) / 10.0f;
    heads.push_back(rest + Vec3(0.1f * std::exp(-t * t), 0.0f, 0.0f));
  }
  const auto offsets = follow_head(heads, rest, 30.0, Shot::face);
  ASSERT_EQ(offsets.size(), heads.size());
  // The peak stays on the centre frame, and the curve stays symmetric about it.
  int peak = 0;
  for (int f = 1; f < frames; ++f)
    if (offsets[static_cast<std::size_t>(f)].x() > offsets[static_cast<std::size_t>(peak)].x()) peak = f;
  EXPECT_EQ(peak, centre);
  for (int k = 1; k <= 50; ++k)
    EXPECT_NEAR(offsets[static_cast<std::size_t>(centre - k)].x(),
                offsets[static_cast<std::size_t>(centre + k)].x(), 1e-5f) << k;
  // Smoothed: lower than the raw peak, but still a real part of it; the other axes stay put.
  EXPECT_LT(offsets[centre].x(), 0.1f);
  EXPECT_GT(offsets[centre].x(), 0.03f);
  for (const Vec3& o : offsets) {
    EXPECT_NEAR(o.y(), 0.0f, 1e-6f);
    EXPECT_NEAR(o.z(), 0.0f, 1e-6f);
  }
  // Jitter from frame to frame is smoothed away.
  std::vector<Vec3> jitter;
  for (int f = 0; f < frames; ++f) jitter.push_back(rest + Vec3(f % 2 ? 0.02f : -0.02f, 0.0f, 0.0f));
  for (const Vec3& o : follow_head(jitter, rest, 30.0, Shot::face)) EXPECT_LT(std::abs(o.x()), 0.01f);
}

}  // namespace
}  // namespace orate::render
