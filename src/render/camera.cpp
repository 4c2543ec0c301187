// Shots framed from the avatar's rest pose; see camera.hpp.
#include "orate/render/camera.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "orate/core/error.hpp"
#include "orate/core/numeric.hpp"
#include "orate/avatar/posing.hpp"

namespace orate::render {
namespace {

using Vec3 = Eigen::Vector3f;

// Vertical field of view of every shot: a portrait lens (about 50 mm on full frame), so the face
// keeps its proportions and the distance changes with the shot instead.
constexpr float kFieldOfView = 27.0f * 3.14159265f / 180.0f;

Eigen::Matrix4f look_at(const Vec3& eye, const Vec3& target, const Vec3& up) {
  const Vec3 f = (target - eye).normalized();
  const Vec3 s = f.cross(up).normalized();
  const Vec3 u = s.cross(f);
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();
  view.block<1, 3>(0, 0) = s.transpose();
  view.block<1, 3>(1, 0) = u.transpose();
  view.block<1, 3>(2, 0) = -f.transpose();
  view(0, 3) = -s.dot(eye);
  view(1, 3) = -u.dot(eye);
  view(2, 3) = f.dot(eye);
  return view;
}

Eigen::Matrix4f perspective(float fov_y, float aspect, float near, float far) {
  const float f = 1.0f / std::tan(fov_y / 2.0f);
  Eigen::Matrix4f p = Eigen::Matrix4f::Zero();
  p(0, 0) = f / aspect;
  p(1, 1) = f;
  p(2, 2) = (far + near) / (near - far);
  p(2, 3) = 2.0f * far * near / (near - far);
  p(3, 2) = -1.0f;
  return p;
}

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

Camera frame_shot(const avatar::Avatar& avatar, Shot shot, double aspect) {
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
  float shown = std::max(shown_top - bottom, min_width / static_cast<float>(aspect));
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
  const Vec3 target(hips.x(), (bottom + shown_top) / 2.0f, front);
  // Far enough that the front of the body fills the shot's height.
  const float distance = shown / 2.0f / std::tan(kFieldOfView / 2.0f);
  Camera camera;
  camera.position = target + Vec3(0.0f, 0.0f, distance);
  camera.view = look_at(camera.position, target, Vec3::UnitY());
  camera.projection = perspective(kFieldOfView, static_cast<float>(aspect),
                                  std::max(0.02f, distance * 0.05f), distance + 20.0f);
  camera.floor_height = floor;
  return camera;
}

}  // namespace orate::render
