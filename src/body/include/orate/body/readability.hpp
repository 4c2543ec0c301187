// Whether a gesture's key pose reads from a camera (issue 18): what a viewer of the video sees of
// a semantic kind, measured in 2D from the humanoid bones' world positions and the camera.
//   - points (you, here, left, right, forward, backward): the forearm and the pointing finger
//     (the index; the thumb when the index is curled, as in a thumb over the shoulder) each
//     at least kMinPointAngleDegrees from the camera's line of sight, so they do not point into
//     the lens and read as a limp hand;
//   - self and thanks: the palm's centre on the chest in the image, between the sternum's top
//     (the neck's base) and its lower end, and between the shoulders;
//   - counting (one to five): the palm within 60 degrees of facing the camera, so the fingers
//     show;
//   - every kind: no point of the judged hand, nor of the other one when raised (above the
//     hips), more than kMaxOutOfFrame of the image's height outside the frame; "up" not at all.
//
//   BonePositions at = ...;                       // world positions, bone by bone, at the stroke
//   View view{camera.view_projection().cast<double>(), camera.position.cast<double>(), 16.0 / 9};
//   Readability r = read_pose(text::SemanticKind::you, active_hand(rest, at), at, view);
//   if (!r.failures.empty()) fmt::print("{}\n", r.failures.front());
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "orate/body/evaluate.hpp"
#include "orate/body/gesture_pose.hpp"
#include "orate/motion/skeleton.hpp"
#include "orate/motion/bone_map.hpp"
#include "orate/text/tags.hpp"

namespace orate::body {

inline constexpr double kMinPointAngleDegrees = 35.0;
inline constexpr double kMinPalmFacing = 0.5;  // cos 60 degrees
inline constexpr double kMaxOutOfFrame = 0.05;

// World positions of a figure's humanoid bones (metres or any unit; unset where it lacks one).
using BonePositions = std::array<std::optional<motion::Vec3>, motion::kBoneCount>;

// A pinhole camera: world to clip space (OpenGL) and where it stands; aspect is width / height.
struct View {
  Eigen::Matrix4d view_projection = Eigen::Matrix4d::Identity();
  motion::Vec3 eye = motion::Vec3::Zero();
  double aspect = 16.0 / 9.0;
  // A camera at `eye` looking at `target` with `up` roughly up, a vertical field of view of
  // `fov_degrees`, for an image of `aspect`.
  static View looking(const motion::Vec3& eye, const motion::Vec3& target, const motion::Vec3& up,
                      double fov_degrees, double aspect);
  // Image coordinates in units of the image's height, origin top left: x in [0, aspect], y in
  // [0, 1] inside the frame.
  Eigen::Vector2d project(const motion::Vec3& world) const;
};

struct Readability {
  Side hand = Side::right;  // the hand judged
  // Degrees between the line of sight and the forearm (elbow to wrist) and the pointing finger
  // (its base to its tip), folded into [0, 90]: 0 points into the lens or straight away from it.
  double forearm_angle = 90.0, finger_angle = 90.0;
  // The palm's centre in the image: 0 at the sternum's top, 1 at its lower end (outside [0, 1]:
  // above or below the chest); sideways, 0 midway between the shoulders, 1 at either one.
  double chest_height = 0.0, chest_side = 0.0;
  double palm_facing = 0.0;  // cosine between the palm's normal and the way to the camera
  double out_of_frame = 0.0;  // the furthest a framed hand's point lies outside, image heights
  std::vector<std::string> failures;  // one line per criterion the pose misses; empty: it reads
};

// The hand doing the gesture: the one whose wrist is further from where it is at rest.
Side active_hand(const BonePositions& rest, const BonePositions& pose);

// The kind's criteria on one pose (with `framing`, the raised hands' too). Throws orate::Error
// when the figure lacks a bone they need (hips, neck, the upper and lower arms and hands, the
// index finger's proximal and distal bones and the little finger's proximal one; `clip` has
// no criteria but framing).
Readability read_pose(text::SemanticKind kind, Side hand, const BonePositions& pose,
                      const View& view, bool framing = true);

// Readability of a motion's semantic gestures, kind by kind (`orate eval body`): each performed
// gesture's pose at its stroke frame, its active hand the one further from the first frame's,
// seen by a camera in front of the figure as it stands in the first frame (facing the way its
// shoulders do, at the middle of hips to head, far enough to show them 1.6 times over). Framing
// is not judged here: the renderer frames the shot from the motion itself (render::frame_shot),
// and `orate gestures sheet` measures it on an avatar. Kinds in SemanticKind order, only those
// performed; empty when the skeleton lacks a bone the criteria need (the neck, the arms, the
// index and little fingers: many mocap rigs have no fingers).
struct KindReadability {
  text::SemanticKind kind = text::SemanticKind::one;
  int gestures = 0;
  int read = 0;
  std::vector<std::string> failures;  // "at 2.35 s: ..." for each criterion missed
};
std::vector<KindReadability> gesture_readability(const motion::Clip& clip, const motion::BoneMap& bones,
                                                 std::span<const PerformedGesture> gestures);

}  // namespace orate::body
