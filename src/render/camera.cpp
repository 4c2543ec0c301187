// Shots framed from the avatar's rest pose; see camera.hpp.
#include "orate/render/camera.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "orate/core/error.hpp"
#include "orate/core/numeric.hpp"
#include "orate/avatar/posing.hpp"
#include "orate/motion/projection.hpp"

namespace orate::render {
namespace {

using Vec3 = Eigen::Vector3f;

// Vertical field of view of every shot: a portrait lens (about 50 mm on full frame), so the face
// keeps its proportions and the distance changes with the shot instead.
constexpr float kFieldOfView = 27.0f * 3.14159265f / 180.0f;

}  // namespace

std::optional<Shot> shot_named(std::string_view name) {
  if (name == "full") return Shot::full;
  if (name == "upper") return Shot::upper;
  if (name == "face") return Shot::face;
  return std::nullopt;
}

std::string_view to_string(Shot shot) {
  switch (shot) {
    case Shot::full: return "full";
    case Shot::upper: return "upper";
    case Shot::face: return "face";
  }
  return "upper";
}

Eigen::Vector2f Camera::project(const Eigen::Vector3f& world, int width, int height) const {
  const Eigen::Vector4f clip = view_projection() * world.homogeneous();
  const float x = clip.x() / clip.w(), y = clip.y() / clip.w();
  return {(x * 0.5f + 0.5f) * static_cast<float>(width),
          (0.5f - y * 0.5f) * static_cast<float>(height)};
}

Camera Camera::moved(const Eigen::Vector3f& offset) const {
  Camera out = *this;
  out.position += offset;
  out.view.block<3, 1>(0, 3) -= view.block<3, 3>(0, 0) * offset;
  return out;
}

std::vector<Eigen::Vector3f> follow_head(std::span<const Eigen::Vector3f> heads,
                                         const Eigen::Vector3f& rest_head, double fps, Shot shot) {
  const float share = shot == Shot::face ? 1.0f : shot == Shot::upper ? 0.5f : 0.0f;
  std::vector<Vec3> out(heads.size(), Vec3::Zero());
  if (share == 0.0f || heads.empty()) return out;
  // A box of +-0.3 s applied twice: a triangle about a second wide, centred, so no lag.
  const int half = std::max(1, static_cast<int>(std::lround(0.3 * fps)));
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<float> offset(heads.size());
    for (std::size_t f = 0; f < heads.size(); ++f) offset[f] = heads[f][axis] - rest_head[axis];
    offset = moving_average<float>(offset, half);
    offset = moving_average<float>(offset, half);
    for (std::size_t f = 0; f < heads.size(); ++f) out[f][axis] = share * offset[f];
  }
  return out;
}

Camera frame_shot(const avatar::Avatar& avatar, Shot shot, double aspect,
                  std::span<const Eigen::Vector3f> reach) {
  if (!(aspect > 0.1 && aspect < 10.0)) fail("camera: image aspect {} is out of range", aspect);
  const auto world = avatar.rest_world_transforms();
  const avatar::Bounds bounds = avatar.rest_bounds();
  const Vec3 head = world[static_cast<std::size_t>(avatar.humanoid.require(motion::Bone::head))].translation();
  const Vec3 hips = world[static_cast<std::size_t>(avatar.humanoid.require(motion::Bone::hips))].translation();
  const float top = bounds.max.y(), floor = bounds.min.y();
  const float height = top - floor;
  // The part of the body each shot shows (bottom, top) and the narrowest width it keeps, in
  // the avatar's own proportions: `upper` ends a little below the hips so hands in front of the
  // belly stay in, `face` starts below the chin (the head bone sits at the skull's base).
  float bottom = floor, shown_top = top, min_width = 0.0f;
  switch (shot) {
    case Shot::full:
      bottom = floor - 0.04f * height;
      shown_top = top + 0.04f * height;
      min_width = 0.6f * height;
      break;
    case Shot::upper:
      bottom = hips.y() - 0.05f * height;
      shown_top = top + 0.05f * height;
      min_width = 0.55f * height;
      break;
    case Shot::face:
      bottom = head.y() - 0.07f * height;
      shown_top = top + 0.025f * height;
      min_width = 0.2f * height;
      break;
  }
  // The front of the body within the shot's height (the face for the face shot, the chest for
  // the upper one), from the vertices at rest.
  float front = -std::numeric_limits<float>::infinity();
  std::vector<avatar::PosedMesh> rest;
  avatar::pose_meshes(avatar, avatar::rest_frame(avatar), rest);
  for (const avatar::PosedMesh& mesh : rest)
    for (const avatar::PosedPrimitive& primitive : mesh.primitives)
      for (const Vec3& p : primitive.positions)
        if (p.y() >= bottom && p.y() <= shown_top) front = std::max(front, p.z());
  if (!std::isfinite(front)) front = bounds.max.z();
  const auto camera_for = [&](float top_edge, float width) {
    const float shown = std::max(top_edge - bottom, width / static_cast<float>(aspect));
    const Vec3 target(hips.x(), bottom + shown / 2.0f, front);
    // Far enough that the front of the body fills the shot's height.
    const float distance = shown / 2.0f / std::tan(kFieldOfView / 2.0f);
    Camera camera;
    camera.position = target + Vec3(0.0f, 0.0f, distance);
    camera.view = motion::look_at<float>(camera.position, target, Vec3::UnitY());
    camera.projection = motion::perspective<float>(kFieldOfView, static_cast<float>(aspect),
                                    std::max(0.02f, distance * 0.05f), distance + 20.0f);
    camera.floor_height = floor;
    return camera;
  };
  Camera camera = camera_for(shown_top, min_width);
  if (shot == Shot::face) return camera;
  // Framed from the motion's extents: the shot grows upward and sideways (its bottom stays) until
  // every point of `reach` lies inside with a margin of kReachMargin of the image. A point in
  // front of the body looks larger than the plane framed, so this goes round a few times.
  constexpr float kReachMargin = 0.03f;
  float width = min_width;
  for (int round = 0; round < 8; ++round) {
    float over_top = 0.0f, over_side = 0.0f;
    for (const Vec3& p : reach) {
      const Eigen::Vector4f clip = camera.view_projection() * p.homogeneous();
      if (clip.w() <= 1e-6f) continue;
      over_top = std::max(over_top, clip.y() / clip.w() - (1.0f - 2.0f * kReachMargin));
      over_side = std::max(over_side, std::abs(clip.x() / clip.w()) - (1.0f - 2.0f * kReachMargin));
    }
    if (over_top <= 1e-4f && over_side <= 1e-4f) break;
    const float shown = std::max(shown_top - bottom, width / static_cast<float>(aspect));
    // With the bottom fixed, a point's clip y is 2 h / shown - 1 (h its height above the
    // bottom); sideways clip x is 2 d / width (d its distance from the middle).
    const float inside = 1.0f - 2.0f * kReachMargin;
    if (over_top > 1e-4f) shown_top = bottom + shown * (1.0f + over_top / (1.0f + inside)) + 1e-4f;
    if (over_side > 1e-4f)
      width = std::max(width, shown * static_cast<float>(aspect)) * (1.0f + over_side / inside) + 1e-4f;
    camera = camera_for(shown_top, width);
  }
  return camera;
}

}  // namespace orate::render
