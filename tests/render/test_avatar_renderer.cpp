// The shaded avatar renderer on the real avatar (brunette-t.glb): framing of each shot, the
// background, the mouth opening with jawOpen, antialiasing, a background image, option checks and
// bad buffers.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "orate/avatar/avatar.hpp"
#include "orate/avatar/posing.hpp"
#include "orate/core/error.hpp"
#include "orate/render/avatar_renderer.hpp"
#include "orate/render/gl_context.hpp"
#include "test_data.hpp"

namespace orate::render {
namespace {

using Vec3 = Eigen::Vector3f;
constexpr int kWidth = 320, kHeight = 180;

const avatar::Avatar* brunette() {
  static const std::optional<avatar::Avatar> loaded = []() -> std::optional<avatar::Avatar> {
    const auto path = test::data_file("avatars/brunette-t.glb");
    if (path.empty()) return std::nullopt;
    return avatar::load_avatar(path);
  }();
  return loaded ? &*loaded : nullptr;
}

#define REQUIRE_AVATAR()                                                   \
  const avatar::Avatar* avatar_ptr = brunette();                           \
  if (!avatar_ptr) GTEST_SKIP() << "avatars/brunette-t.glb not available"; \
  const avatar::Avatar& avatar = *avatar_ptr

// A rendered frame, bottom row first, with pixel access by (x, row from the top).
struct Frame {
  int width = kWidth, height = kHeight;
  std::vector<std::uint8_t> rgba;
  const std::uint8_t* at(int x, int y_top) const {
    return &rgba[(static_cast<std::size_t>(height - 1 - y_top) * width + x) * 4];
  }
};

Frame render_frame(const avatar::Avatar& avatar, const RenderOptions& options,
                   const avatar::AvatarFrame& pose, Camera* camera = nullptr) {
  AvatarRenderer renderer(avatar, options);
  std::vector<avatar::PosedMesh> posed;
  avatar::pose_meshes(avatar, pose, posed);
  Frame frame{options.width, options.height, std::vector<std::uint8_t>(renderer.frame_bytes())};
  renderer.render(pose, posed, frame.rgba);
  if (camera) *camera = renderer.camera();
  return frame;
}

RenderOptions small(Shot shot, Antialias antialias = Antialias::fxaa) {
  RenderOptions options;
  options.width = kWidth;
  options.height = kHeight;
  options.shot = shot;
  options.antialias = antialias;
  options.background = Vec3(0.2f, 0.4f, 0.6f);  // unlike skin, hair and clothes
  options.floor = false;
  return options;
}

std::array<int, 3> expected_colour(const Vec3& c) {
  return {static_cast<int>(std::lround(255.0f * c.x())), static_cast<int>(std::lround(255.0f * c.y())),
          static_cast<int>(std::lround(255.0f * c.z()))};
}

bool near_colour(const std::uint8_t* pixel, const std::array<int, 3>& colour, int tolerance) {
  for (int c = 0; c < 3; ++c)
    if (std::abs(static_cast<int>(pixel[c]) - colour[static_cast<std::size_t>(c)]) > tolerance) return false;
  return true;
}

// Pixels that are not the background (more than 2 levels off in some channel).
std::vector<bool> avatar_mask(const Frame& frame, const Vec3& background) {
  const auto colour = expected_colour(background);
  std::vector<bool> mask(static_cast<std::size_t>(frame.width) * frame.height);
  for (int y = 0; y < frame.height; ++y)
    for (int x = 0; x < frame.width; ++x)
      mask[static_cast<std::size_t>(y) * frame.width + x] = !near_colour(frame.at(x, y), colour, 2);
  return mask;
}

int channel_difference(const Frame& a, const Frame& b, int x, int y) {
  int most = 0;
  for (int c = 0; c < 3; ++c) most = std::max(most, std::abs(static_cast<int>(a.at(x, y)[c]) - b.at(x, y)[c]));
  return most;
}

TEST(AvatarRenderer, EachShotFramesTheAvatarOnTheBackground) {
  REQUIRE_AVATAR();
  auto context = GlContext::create();
  const avatar::AvatarFrame rest = avatar::rest_frame(avatar);
  for (const Shot shot : {Shot::full, Shot::upper, Shot::face}) {
    SCOPED_TRACE(std::string(to_string(shot)));
    const RenderOptions options = small(shot);
    const Frame frame = render_frame(avatar, options, rest);
    ASSERT_EQ(frame.rgba.size(), static_cast<std::size_t>(kWidth) * kHeight * 4);
    // The background at the corners, exactly the clear colour; opaque everywhere.
    const auto background = expected_colour(options.background);
    for (const auto& [x, y] : std::vector<std::pair<int, int>>{{0, 0}, {kWidth - 1, 0}, {0, kHeight - 1}, {kWidth - 1, kHeight - 1}})
      EXPECT_TRUE(near_colour(frame.at(x, y), background, 1))
          << "corner " << x << "," << y << ": " << int(frame.at(x, y)[0]) << " " << int(frame.at(x, y)[1])
          << " " << int(frame.at(x, y)[2]);
    for (std::size_t i = 3; i < frame.rgba.size(); i += 4) ASSERT_EQ(frame.rgba[i], 255) << i;
    // The avatar covers a sensible part of the frame.
    const auto mask = avatar_mask(frame, options.background);
    const double share = static_cast<double>(std::count(mask.begin(), mask.end(), true)) /
                         static_cast<double>(mask.size());
    EXPECT_GT(share, 0.02);
    EXPECT_LT(share, 0.8);
    // Not cut off: nothing touches the top row (the head has room); the full shot leaves the
    // bottom row and the sides (the rest pose's arms) free too. Upper and face shots cut the body
    // at the bottom.
    auto row_has_avatar = [&](int y) {
      for (int x = 0; x < kWidth; ++x)
        if (mask[static_cast<std::size_t>(y) * kWidth + x]) return true;
      return false;
    };
    auto column_has_avatar = [&](int x) {
      for (int y = 0; y < kHeight; ++y)
        if (mask[static_cast<std::size_t>(y) * kWidth + x]) return true;
      return false;
    };
    EXPECT_FALSE(row_has_avatar(0)) << "the head is cut off";
    if (shot == Shot::full) {
      EXPECT_FALSE(row_has_avatar(kHeight - 1)) << "the feet are cut off";
      EXPECT_FALSE(column_has_avatar(0)) << "the arms are cut off";
      EXPECT_FALSE(column_has_avatar(kWidth - 1)) << "the arms are cut off";
    } else {
      EXPECT_TRUE(row_has_avatar(kHeight - 1)) << "the body should run off the bottom";
    }
  }
}

TEST(AvatarRenderer, FloorCastsAContactShadowUnderTheFeet) {
  REQUIRE_AVATAR();
  auto context = GlContext::create();
  const avatar::AvatarFrame rest = avatar::rest_frame(avatar);
  RenderOptions options = small(Shot::full);
  Camera camera;
  const Frame plain = render_frame(avatar, options, rest, &camera);
  options.floor = true;
  const Frame floor = render_frame(avatar, options, rest);
  // Beside the feet on the floor (in front of and to the side of the toes): darker with a floor,
  // the background without.
  const auto bounds = avatar.rest_bounds();
  const auto world = avatar.rest_world_transforms();
  const Vec3 foot = world[static_cast<std::size_t>(avatar.humanoid.require(motion::Bone::left_foot))].translation();
  const auto p = camera.project(Vec3(foot.x() + 0.12f, bounds.min.y(), foot.z()), kWidth, kHeight);
  const int x = static_cast<int>(p.x()), y = std::min(kHeight - 1, static_cast<int>(p.y()));
  const auto background = expected_colour(options.background);
  EXPECT_TRUE(near_colour(plain.at(x, y), background, 1));
  EXPECT_LT(floor.at(x, y)[2] + 3, plain.at(x, y)[2]) << "no shadow at " << x << "," << y;
  // Far from the avatar the floor is invisible.
  EXPECT_TRUE(near_colour(floor.at(0, kHeight - 1), background, 1));
  EXPECT_TRUE(near_colour(floor.at(0, 0), background, 1));
}

TEST(AvatarRenderer, JawOpenMovesTheMouthOnly) {
  REQUIRE_AVATAR();
  auto context = GlContext::create();
  const auto refs = avatar.morph_targets_named("jawOpen");
  ASSERT_FALSE(refs.empty());
  const auto head_mesh = std::find_if(avatar.meshes.begin(), avatar.meshes.end(),
                                      [](const avatar::Mesh& m) { return m.name == "Wolf3D_Head"; });
  ASSERT_NE(head_mesh, avatar.meshes.end());
  const int head = static_cast<int>(head_mesh - avatar.meshes.begin());

  avatar::AvatarFrame closed = avatar::rest_frame(avatar);
  avatar::AvatarFrame open = closed;
  for (const auto& ref : refs) {
    closed.weights[static_cast<std::size_t>(ref.mesh)][static_cast<std::size_t>(ref.target)] = 0.0f;
    open.weights[static_cast<std::size_t>(ref.mesh)][static_cast<std::size_t>(ref.target)] = 1.0f;
  }
  const RenderOptions options = small(Shot::face);
  Camera camera;
  const Frame shut = render_frame(avatar, options, closed, &camera);
  const Frame wide = render_frame(avatar, options, open);

  // The mouth: where the vertices that jawOpen moves on the head sit (rest pose, world space).
  const auto ref = std::find_if(refs.begin(), refs.end(), [&](const auto& r) { return r.mesh == head; });
  ASSERT_NE(ref, refs.end());
  std::vector<avatar::PosedMesh> posed;
  avatar::pose_meshes(avatar, closed, posed);
  const auto& primitive = head_mesh->primitives[0];
  const auto& deltas = primitive.targets[static_cast<std::size_t>(ref->target)].position_deltas;
  float largest = 0.0f;
  for (const Vec3& d : deltas) largest = std::max(largest, d.norm());
  ASSERT_GT(largest, 0.0f);
  Vec3 sum = Vec3::Zero();
  int moved = 0;
  for (std::size_t v = 0; v < deltas.size(); ++v)
    if (deltas[v].norm() > 0.25f * largest) {
      sum += posed[static_cast<std::size_t>(head)].primitives[0].positions[v];
      ++moved;
    }
  ASSERT_GT(moved, 10);
  const auto mouth = camera.project(sum / static_cast<float>(moved), kWidth, kHeight);
  ASSERT_GT(mouth.x(), 0.0f);
  ASSERT_LT(mouth.x(), static_cast<float>(kWidth));
  ASSERT_GT(mouth.y(), 0.0f);
  ASSERT_LT(mouth.y(), static_cast<float>(kHeight));

  // Around the mouth, many pixels change a lot.
  const int radius = 6;
  int changed = 0, total = 0;
  for (int y = static_cast<int>(mouth.y()) - radius; y <= static_cast<int>(mouth.y()) + radius; ++y)
    for (int x = static_cast<int>(mouth.x()) - radius; x <= static_cast<int>(mouth.x()) + radius; ++x) {
      if (x < 0 || y < 0 || x >= kWidth || y >= kHeight) continue;
      ++total;
      if (channel_difference(shut, wide, x, y) > 20) ++changed;
    }
  EXPECT_GT(changed, total / 5) << changed << " of " << total << " pixels around the mouth at "
                                << mouth.transpose() << " changed";

  // The eyes and the image's corners stay as they were.
  const auto world = avatar.rest_world_transforms();
  for (const int eye : {avatar.humanoid.left_eye, avatar.humanoid.right_eye}) {
    ASSERT_GE(eye, 0);
    const auto p = camera.project(world[static_cast<std::size_t>(eye)].translation(), kWidth, kHeight);
    ASSERT_LT(p.y(), mouth.y() - 2 * radius) << "the eyes should be well above the mouth";
    for (int y = static_cast<int>(p.y()) - 2; y <= static_cast<int>(p.y()) + 2; ++y)
      for (int x = static_cast<int>(p.x()) - 2; x <= static_cast<int>(p.x()) + 2; ++x)
        EXPECT_LE(channel_difference(shut, wide, x, y), 3) << "eye pixel " << x << "," << y;
  }
  for (const auto& [x, y] : std::vector<std::pair<int, int>>{{0, 0}, {kWidth - 1, 0}, {0, kHeight - 1}, {kWidth - 1, kHeight - 1}})
    EXPECT_EQ(channel_difference(shut, wide, x, y), 0);
  // And most of the frame does not change at all.
  int unchanged = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) unchanged += channel_difference(shut, wide, x, y) <= 3;
  EXPECT_GT(unchanged, kWidth * kHeight * 8 / 10);
}

TEST(AvatarRenderer, AntialiasingSmoothsEdgesOnly) {
  REQUIRE_AVATAR();
  auto context = GlContext::create();
  const avatar::AvatarFrame rest = avatar::rest_frame(avatar);
  // Larger than the other tests: at 320x180 the whole avatar is little but edges.
  const int width = 640, height = 360;
  auto options = [&](Antialias antialias) {
    RenderOptions o = small(Shot::upper, antialias);
    o.width = width;
    o.height = height;
    return o;
  };
  const Frame none = render_frame(avatar, options(Antialias::none), rest);
  const Frame fxaa = render_frame(avatar, options(Antialias::fxaa), rest);
  const Frame msaa = render_frame(avatar, options(Antialias::msaa), rest);
  const Vec3 background = small(Shot::upper).background;
  const auto mask = avatar_mask(none, background);
  const long area = std::count(mask.begin(), mask.end(), true);
  ASSERT_GT(area, 1000);

  auto luma = [](const Frame& f, int x, int y) {
    const std::uint8_t* p = f.at(x, y);
    return 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
  };
  long changed = 0, away_from_edges = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      if (channel_difference(none, fxaa, x, y) == 0) continue;
      ++changed;
      // FXAA only blends where the neighbourhood has contrast: an edge.
      double low = 255.0, high = 0.0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = std::clamp(x + dx, 0, width - 1), yy = std::clamp(y + dy, 0, height - 1);
          low = std::min(low, luma(none, xx, yy));
          high = std::max(high, luma(none, xx, yy));
        }
      if (high - low < 4.0) ++away_from_edges;
    }
  EXPECT_GT(changed, 0) << "FXAA changed nothing";
  EXPECT_LT(changed, area / 3) << "FXAA changed " << changed << " pixels of an avatar of " << area;
  EXPECT_EQ(away_from_edges, 0) << "FXAA changed pixels in flat areas";

  // MSAA draws the same avatar: it changes some pixels (the edges), about the same coverage.
  long msaa_changed = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) msaa_changed += channel_difference(none, msaa, x, y) > 0;
  EXPECT_GT(msaa_changed, 0);
  const auto msaa_mask = avatar_mask(msaa, background);
  const long msaa_area = std::count(msaa_mask.begin(), msaa_mask.end(), true);
  EXPECT_NEAR(static_cast<double>(msaa_area), static_cast<double>(area), 0.1 * static_cast<double>(area));
  const auto colour = expected_colour(background);
  for (const Frame* f : {&fxaa, &msaa}) {
    EXPECT_TRUE(near_colour(f->at(0, 0), colour, 1));
    EXPECT_TRUE(near_colour(f->at(width - 1, height - 1), colour, 1));
  }
}

TEST(AvatarRenderer, BackgroundImageCoversTheFrame) {
  REQUIRE_AVATAR();
  auto context = GlContext::create();
  // 2x2, rows top to bottom: red, green / blue, white.
  Image image;
  image.width = 2;
  image.height = 2;
  image.rgba = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
  for (const Shot shot : {Shot::upper, Shot::full}) {
    SCOPED_TRACE(std::string(to_string(shot)));
    RenderOptions options = small(shot);
    options.background_image = image;
    options.floor = true;
    const Frame frame = render_frame(avatar, options, avatar::rest_frame(avatar));
    const std::array<int, 3> red{255, 0, 0}, green{0, 255, 0}, blue{0, 0, 255}, white{255, 255, 255};
    auto show = [&](int x, int y) {
      const std::uint8_t* p = frame.at(x, y);
      return std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]);
    };
    EXPECT_TRUE(near_colour(frame.at(0, 0), red, 8)) << "top left: " << show(0, 0);
    EXPECT_TRUE(near_colour(frame.at(kWidth - 1, 0), green, 8)) << "top right: " << show(kWidth - 1, 0);
    EXPECT_TRUE(near_colour(frame.at(0, kHeight - 1), blue, 8)) << "bottom left: " << show(0, kHeight - 1);
    EXPECT_TRUE(near_colour(frame.at(kWidth - 1, kHeight - 1), white, 8))
        << "bottom right: " << show(kWidth - 1, kHeight - 1);
    // The background colour does not show anywhere near the corners.
    EXPECT_FALSE(near_colour(frame.at(4, 4), expected_colour(options.background), 10));
  }
}

TEST(AvatarRenderer, CheckRejectsBadOptions) {
  EXPECT_NO_THROW(check(RenderOptions{}));
  auto message = [](const RenderOptions& options) { return test::error_of([&] { check(options); }); };
  RenderOptions o;
  for (const int width : {0, 15, 7681, -4}) {
    o = RenderOptions{};
    o.width = width;
    EXPECT_NE(message(o).find("width"), std::string::npos) << width << ": " << message(o);
  }
  for (const int height : {0, 15, 4321}) {
    o = RenderOptions{};
    o.height = height;
    EXPECT_NE(message(o).find("height"), std::string::npos) << height << ": " << message(o);
  }
  o = RenderOptions{};
  o.width = 16;
  o.height = 16;
  EXPECT_NO_THROW(check(o));
  for (const Vec3& colour : {Vec3(-0.1f, 0.5f, 0.5f), Vec3(0.5f, 1.5f, 0.5f), Vec3(0.5f, 0.5f, std::nanf(""))}) {
    o = RenderOptions{};
    o.background = colour;
    EXPECT_NE(message(o).find("background"), std::string::npos) << colour.transpose();
  }
  o = RenderOptions{};
  o.background_image = Image{2, 2, std::vector<std::uint8_t>(15)};  // one byte short
  EXPECT_NE(message(o).find("background image"), std::string::npos) << message(o);
  o.background_image = Image{0, 0, {}};
  EXPECT_NE(message(o).find("background image"), std::string::npos) << message(o);
  o.background_image = Image{1, 1, {1, 2, 3, 255}};
  EXPECT_NO_THROW(check(o));
  EXPECT_EQ(antialias_named("off"), Antialias::none);
  EXPECT_EQ(antialias_named("fxaa"), Antialias::fxaa);
  EXPECT_EQ(antialias_named("msaa"), Antialias::msaa);
  EXPECT_FALSE(antialias_named("none").has_value());
  EXPECT_FALSE(antialias_named("ssaa").has_value());
}

TEST(AvatarRenderer, ConstructorRefusesBadOptions) {
  REQUIRE_AVATAR();
  auto context = GlContext::create();
  RenderOptions o = small(Shot::upper);
  o.width = 8;
  EXPECT_THROW(AvatarRenderer(avatar, o), Error);
  avatar::Avatar no_bones;
  EXPECT_THROW(AvatarRenderer(no_bones, small(Shot::upper)), Error);
}

TEST(AvatarRenderer, WrongBuffersThrow) {
  REQUIRE_AVATAR();
  auto context = GlContext::create();
  AvatarRenderer renderer(avatar, small(Shot::face));
  EXPECT_EQ(renderer.frame_bytes(), static_cast<std::size_t>(kWidth) * kHeight * 4);
  const avatar::AvatarFrame rest = avatar::rest_frame(avatar);
  std::vector<avatar::PosedMesh> posed;
  avatar::pose_meshes(avatar, rest, posed);
  std::vector<std::uint8_t> rgba(renderer.frame_bytes());

  std::vector<avatar::PosedMesh> short_posed(posed.begin(), posed.end() - 1);
  EXPECT_THROW(renderer.render(rest, short_posed, rgba), Error);
  EXPECT_THROW(renderer.render(rest, {}, rgba), Error);
  auto missing_primitive = posed;
  missing_primitive[0].primitives.clear();
  EXPECT_THROW(renderer.render(rest, missing_primitive, rgba), Error);
  auto missing_vertices = posed;
  missing_vertices[0].primitives[0].positions.pop_back();
  EXPECT_THROW(renderer.render(rest, missing_vertices, rgba), Error);
  std::vector<std::uint8_t> too_small(rgba.size() - 4), too_big(rgba.size() + 4);
  EXPECT_THROW(renderer.render(rest, posed, too_small), Error);
  EXPECT_THROW(renderer.render(rest, posed, too_big), Error);
  // After the errors the renderer still draws.
  EXPECT_NO_THROW(renderer.render(rest, posed, rgba));
  EXPECT_NE(std::count(rgba.begin(), rgba.end(), rgba[0]), static_cast<long>(rgba.size()));
}

TEST(AvatarRenderer, SetCameraMovesTheAvatarInTheFrame) {
  REQUIRE_AVATAR();
  auto context = GlContext::create();
  const RenderOptions options = small(Shot::face, Antialias::none);
  AvatarRenderer renderer(avatar, options);
  const avatar::AvatarFrame rest = avatar::rest_frame(avatar);
  std::vector<avatar::PosedMesh> posed;
  avatar::pose_meshes(avatar, rest, posed);
  Frame before{kWidth, kHeight, std::vector<std::uint8_t>(renderer.frame_bytes())};
  renderer.render(rest, posed, before.rgba);
  const Camera start = renderer.camera();
  renderer.set_camera(start.moved(Vec3(0.05f, 0.0f, 0.0f)));  // camera right: avatar goes left
  Frame after = before;
  renderer.render(rest, posed, after.rgba);
  auto centre_x = [&](const Frame& f) {
    const auto mask = avatar_mask(f, options.background);
    double sum = 0.0;
    long count = 0;
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x)
        if (mask[static_cast<std::size_t>(y) * kWidth + x]) {
          sum += x;
          ++count;
        }
    return count ? sum / static_cast<double>(count) : 0.0;
  };
  EXPECT_LT(centre_x(after), centre_x(before) - 5.0);
  EXPECT_LT((renderer.camera().position - start.position - Vec3(0.05f, 0.0f, 0.0f)).norm(), 1e-5f);
}

}  // namespace
}  // namespace orate::render
