// Whether a key pose reads from a camera; see readability.hpp.
#include "orate/body/readability.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "orate/core/error.hpp"
#include "orate/motion/projection.hpp"
#include "orate/motion/skeleton.hpp"

namespace orate::body {
namespace {

using motion::Bone;
using motion::Vec3;
using text::SemanticKind;

constexpr double kDegrees = 180.0 / 3.14159265358979323846;
// The sternum's lower end, as a share of the way from the neck's base down to the hips.
constexpr double kSternumLength = 0.38;

const Vec3& need(const BonePositions& pose, Bone bone) {
  const auto& p = pose[static_cast<std::size_t>(bone)];
  if (!p) fail("readability: the figure has no {} bone", motion::bone_name(bone));
  return *p;
}

Bone sided(Side side, Bone left, Bone right) { return side == Side::left ? left : right; }

struct Hand {
  Vec3 elbow, wrist, index_base, index_tip, little_base;
  Vec3 point_base, point_tip;  // the finger that points: the index, or a thumb when it is curled
};

// A finger's tip: its distal bone's joint is the last knuckle, so go on by the last bone's
// length again.
Vec3 tip(const BonePositions& pose, Bone proximal, Bone intermediate, Bone distal) {
  const Vec3& end = need(pose, distal);
  const auto& middle = pose[static_cast<std::size_t>(intermediate)];
  return end + (end - (middle ? *middle : need(pose, proximal))) * (middle ? 1.0 : 0.5);
}

Hand hand_of(const BonePositions& pose, Side side) {
  const bool l = side == Side::left;
  Hand h;
  h.elbow = need(pose, sided(side, Bone::left_lower_arm, Bone::right_lower_arm));
  h.wrist = need(pose, sided(side, Bone::left_hand, Bone::right_hand));
  h.index_base = need(pose, l ? Bone::left_index_proximal : Bone::right_index_proximal);
  h.index_tip = tip(pose, l ? Bone::left_index_proximal : Bone::right_index_proximal,
                    l ? Bone::left_index_intermediate : Bone::right_index_intermediate,
                    l ? Bone::left_index_distal : Bone::right_index_distal);
  h.little_base = need(pose, l ? Bone::left_little_proximal : Bone::right_little_proximal);
  h.point_base = h.index_base;
  h.point_tip = h.index_tip;
  // A thumb pointing (over the shoulder, thumbs up) with the index curled: the thumb is the
  // finger that points. Straightness: the chord from base to tip over the path through the
  // joints (1 straight, about 0.6 curled into the palm).
  const auto at = [&](Bone left, Bone right) { return pose[static_cast<std::size_t>(l ? left : right)]; };
  const auto thumb = at(Bone::left_thumb_proximal, Bone::right_thumb_proximal);
  const auto thumb_end = at(Bone::left_thumb_distal, Bone::right_thumb_distal);
  const auto index_middle = at(Bone::left_index_intermediate, Bone::right_index_intermediate);
  if (thumb && thumb_end && index_middle) {
    const Vec3 index_end = need(pose, l ? Bone::left_index_distal : Bone::right_index_distal);
    const Vec3 thumb_tip = 2.0 * *thumb_end - *thumb;
    const double index_straight =
        (h.index_tip - h.index_base).norm() /
        std::max(1e-9, (*index_middle - h.index_base).norm() + (index_end - *index_middle).norm() +
                           (h.index_tip - index_end).norm());
    if (index_straight < 0.8) {
      h.point_base = *thumb;
      h.point_tip = thumb_tip;
    }
  }
  return h;
}

// Degrees between a direction and the line of sight to `at`, folded into [0, 90].
double sight_angle(const Vec3& direction, const Vec3& at, const View& view) {
  const Vec3 sight = at - view.eye;
  if (direction.norm() < 1e-9 || sight.norm() < 1e-9) return 0.0;
  const double c = std::abs(direction.normalized().dot(sight.normalized()));
  return std::acos(std::min(1.0, c)) * kDegrees;
}

double outside(const Eigen::Vector2d& p, double aspect) {
  return std::max({0.0, -p.x(), p.x() - aspect, -p.y(), p.y() - 1.0});
}

bool is_point(SemanticKind kind) {
  return kind == SemanticKind::you || kind == SemanticKind::here || kind == SemanticKind::left ||
         kind == SemanticKind::right || kind == SemanticKind::forward ||
         kind == SemanticKind::backward;
}

bool is_count(SemanticKind kind) {
  return kind == SemanticKind::one || kind == SemanticKind::two || kind == SemanticKind::three ||
         kind == SemanticKind::four || kind == SemanticKind::five;
}

}  // namespace

Eigen::Vector2d View::project(const Vec3& world) const {
  const Eigen::Vector4d clip = view_projection * world.homogeneous();
  const double w = std::abs(clip.w()) > 1e-12 ? clip.w() : 1e-12;
  return {(clip.x() / w * 0.5 + 0.5) * aspect, 0.5 - clip.y() / w * 0.5};
}

Side active_hand(const BonePositions& rest, const BonePositions& pose) {
  const double left = (need(pose, Bone::left_hand) - need(rest, Bone::left_hand)).norm();
  const double right = (need(pose, Bone::right_hand) - need(rest, Bone::right_hand)).norm();
  return left > right ? Side::left : Side::right;
}

View View::looking(const Vec3& eye, const Vec3& target, const Vec3& up, double fov_degrees,
                   double aspect) {
  const double distance = (target - eye).norm();
  const Eigen::Matrix4d look = motion::look_at<double>(eye, target, up);
  const Eigen::Matrix4d projection =
      motion::perspective<double>(fov_degrees / kDegrees, aspect, 0.01 * distance, 100.0 * distance);
  View view;
  view.view_projection = projection * look;
  view.eye = eye;
  view.aspect = aspect;
  return view;
}

Readability read_pose(SemanticKind kind, Side side, const BonePositions& pose, const View& view,
                      bool framing) {
  Readability r;
  r.hand = side;
  const std::string name(text::to_string(kind));

  // Framing: every point of the hand doing the gesture, and of the other when it is raised
  // above the hips in the image (a hand hanging at rest is meant to be out of the upper shot).
  const double hips_row = view.project(need(pose, Bone::hips)).y();
  for (const Side s : {Side::left, Side::right}) {
    const Hand h = hand_of(pose, s);
    if (s != side && view.project(h.wrist).y() > hips_row) continue;
    for (const Vec3& p : {h.wrist, h.index_tip, h.index_base, h.little_base})
      r.out_of_frame = std::max(r.out_of_frame, outside(view.project(p), view.aspect));
  }
  const double frame_limit = kind == SemanticKind::up ? 0.0 : kMaxOutOfFrame;
  if (framing && r.out_of_frame > frame_limit + 1e-9)
    r.failures.push_back(fmt::format("{}: a hand is {:.1f}% of the image's height out of "
                                     "frame (at most {:.0f}%)",
                                     name, 100.0 * r.out_of_frame, 100.0 * frame_limit));

  const Hand h = hand_of(pose, side);
  r.forearm_angle = sight_angle(h.wrist - h.elbow, h.wrist, view);
  r.finger_angle = sight_angle(h.point_tip - h.point_base, h.point_tip, view);
  if (is_point(kind)) {
    if (r.forearm_angle < kMinPointAngleDegrees)
      r.failures.push_back(fmt::format("{}: the forearm is {:.0f} degrees from the line of sight "
                                       "(at least {:.0f})",
                                       name, r.forearm_angle, kMinPointAngleDegrees));
    if (r.finger_angle < kMinPointAngleDegrees)
      r.failures.push_back(fmt::format("{}: the pointing finger is {:.0f} degrees from the line of "
                                       "sight (at least {:.0f})",
                                       name, r.finger_angle, kMinPointAngleDegrees));
  }

  // The chest in the image: the sternum from the neck's base down, between the shoulders.
  const Vec3& neck = need(pose, Bone::neck);
  const Vec3 sternum_end = neck + kSternumLength * (need(pose, Bone::hips) - neck);
  const Eigen::Vector2d top = view.project(neck), bottom = view.project(sternum_end);
  const Eigen::Vector2d left = view.project(need(pose, Bone::left_upper_arm));
  const Eigen::Vector2d right = view.project(need(pose, Bone::right_upper_arm));
  const Eigen::Vector2d palm = view.project((h.wrist + h.index_base + h.little_base) / 3.0);
  const double span = bottom.y() - top.y();
  r.chest_height = std::abs(span) > 1e-9 ? (palm.y() - top.y()) / span : 0.0;
  const double half = std::abs(left.x() - right.x()) / 2.0;
  r.chest_side = half > 1e-9 ? std::abs(palm.x() - (left.x() + right.x()) / 2.0) / half : 0.0;
  if (kind == SemanticKind::self || kind == SemanticKind::thanks) {
    if (r.chest_height < 0.0 || r.chest_height > 1.0)
      r.failures.push_back(fmt::format("{}: the palm is {} the chest ({:.2f} of the sternum's "
                                       "length from its top)",
                                       name, r.chest_height < 0.0 ? "above" : "below",
                                       r.chest_height));
    if (r.chest_side > 1.0)
      r.failures.push_back(fmt::format("{}: the palm is beside the chest ({:.2f} of the way "
                                       "out to a shoulder)",
                                       name, r.chest_side));
  }

  // The palm's normal: across the hand from the index finger's base to the little finger's,
  // the side the palm faces (the right hand's sense, mirrored for the left).
  Vec3 normal = (h.index_base - h.wrist).cross(h.little_base - h.wrist);
  if (side == Side::left) normal = -normal;
  const Vec3 to_camera = view.eye - (h.wrist + h.index_base + h.little_base) / 3.0;
  r.palm_facing = normal.norm() > 1e-12 && to_camera.norm() > 1e-12
                      ? normal.normalized().dot(to_camera.normalized())
                      : 0.0;
  if (is_count(kind) && r.palm_facing < kMinPalmFacing)
    r.failures.push_back(fmt::format("{}: the palm is {:.0f} degrees from facing the camera (at "
                                     "most 60)",
                                     name, std::acos(std::clamp(r.palm_facing, -1.0, 1.0)) * kDegrees));
  return r;
}

std::vector<KindReadability> gesture_readability(const motion::Clip& clip, const motion::BoneMap& bones,
                                                 std::span<const PerformedGesture> gestures) {
  std::vector<KindReadability> out;
  if (gestures.empty() || clip.frames.empty()) return out;
  // A skeleton without the bones the criteria need (no fingers: many mocap rigs) is not judged.
  for (const Bone bone : {Bone::hips, Bone::neck, Bone::head, Bone::left_upper_arm, Bone::right_upper_arm,
                          Bone::left_lower_arm, Bone::right_lower_arm, Bone::left_hand, Bone::right_hand,
                          Bone::left_index_proximal, Bone::right_index_proximal, Bone::left_index_distal,
                          Bone::right_index_distal, Bone::left_little_proximal, Bone::right_little_proximal})
    if (!bones.has(bone)) return out;
  const auto positions_at = [&](int frame) {
    const std::vector<motion::Transform> world =
        motion::forward_kinematics(clip.skeleton, clip.frames[static_cast<std::size_t>(frame)]);
    BonePositions at;
    for (const Bone bone : motion::all_bones())
      if (const auto joint = bones.find(bone))
        at[static_cast<std::size_t>(bone)] = world[static_cast<std::size_t>(*joint)].position;
    return at;
  };
  const BonePositions first = positions_at(0);
  // The figure's own frame in the first frame: up along the trunk, left across the shoulders.
  const Vec3& hips = need(first, Bone::hips);
  const Vec3& head = need(first, Bone::head);
  const Vec3 up = (head - hips).normalized();
  const Vec3 left = need(first, Bone::left_upper_arm) - need(first, Bone::right_upper_arm);
  const Vec3 forward = left.cross(up).normalized();
  const Vec3 target = (hips + head) / 2.0;
  const double shown = 1.6 * (head - hips).norm();
  constexpr double kFieldOfView = 27.0;
  const double distance = shown / 2.0 / std::tan(kFieldOfView / kDegrees / 2.0);
  const View view = View::looking(target + distance * forward, target, up, kFieldOfView, 16.0 / 9.0);
  std::array<std::optional<KindReadability>, text::kSemanticKindCount> kinds;
  for (const PerformedGesture& g : gestures) {
    if (g.kind == SemanticKind::clip) continue;
    const int frame = std::clamp(static_cast<int>(std::lround(g.stroke_time * clip.frame_rate)), 0,
                                 clip.frame_count() - 1);
    const BonePositions at = positions_at(frame);
    const Readability r = read_pose(g.kind, active_hand(first, at), at, view, false);
    auto& k = kinds[static_cast<std::size_t>(g.kind)];
    if (!k) k = KindReadability{g.kind, 0, 0, {}};
    ++k->gestures;
    if (r.failures.empty()) ++k->read;
    for (const std::string& failure : r.failures)
      k->failures.push_back(fmt::format("at {:.2f} s: {}", g.stroke_time, failure));
  }
  for (const auto& k : kinds)
    if (k) out.push_back(*k);
  return out;
}

}  // namespace orate::body
