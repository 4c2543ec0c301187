// Cameras framed from an avatar's bounds: `full` (head to feet), `upper` (head to hips, the
// default: where co-speech gestures happen) and `face` (head and neck). The camera stands in
// front of the avatar (glTF avatars face +Z), level with the middle of the shot, and looks
// straight at it. Through a video it follows the head slowly (follow_head): fully in the face
// shot, so bows and leans stay in frame, half way in the upper shot, not at all in the full one.
//
//   auto shot = orate::render::shot_named("upper");                 // std::nullopt if unknown
//   orate::render::Camera camera = orate::render::frame_shot(avatar, *shot, 1280.0 / 720.0);
//   Eigen::Vector2f pixel = camera.project(world_point, 1280, 720);  // top-left origin
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "orate/avatar/avatar.hpp"

namespace orate::render {

enum class Shot { full, upper, face };
std::optional<Shot> shot_named(std::string_view name);  // "full", "upper", "face"
std::string_view to_string(Shot shot);

struct Camera {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();        // world to camera
  Eigen::Matrix4f projection = Eigen::Matrix4f::Identity();  // OpenGL clip space
  float floor_height = 0.0f;  // world Y of the floor the avatar stands on

  Eigen::Matrix4f view_projection() const { return projection * view; }
  // Pixel coordinates of a world point in a width x height image, origin top left.
  Eigen::Vector2f project(const Eigen::Vector3f& world, int width, int height) const;
  // The same camera moved by `offset` (it keeps looking the same way).
  Camera moved(const Eigen::Vector3f& offset) const;
};

// The shot of the avatar at rest (its bounds and humanoid bones: head, hips), for an image of
// aspect width / height, grown upward and sideways (the upper and full shots; its bottom stays)
// so that every world point of `reach` (the hands through a performance: framing from the
// motion's extents, issue 18) is inside with 3% of the image to spare. Throws orate::Error for
// an avatar without the head and hips bones or an aspect outside (0.1, 10).
Camera frame_shot(const avatar::Avatar& avatar, Shot shot, double aspect,
                  std::span<const Eigen::Vector3f> reach = {});

// Per frame, how far to move the shot's camera: the head's offset from its rest position
// (`heads`: its world position in each frame), smoothed over about a second without lag and
// scaled by the shot's share (face 1, upper 0.5, full 0).
std::vector<Eigen::Vector3f> follow_head(std::span<const Eigen::Vector3f> heads,
                                         const Eigen::Vector3f& rest_head, double fps, Shot shot);

}  // namespace orate::render
