// Key poses of authored gestures; see gesture_pose.hpp and docs/gestures.md.
#include "orate/body/gesture_pose.hpp"

#include <array>
#include <cmath>

#include "orate/core/error.hpp"
#include "orate/motion/ik.hpp"

namespace orate::body {
namespace {

using motion::Bone;
using motion::Quat;
using motion::Vec3;

constexpr double kDegrees = 3.14159265358979323846 / 180.0;

template <typename E, std::size_t N>
std::optional<E> named(std::string_view name, const std::array<const char*, N>& names) {
  for (std::size_t i = 0; i < N; ++i)
    if (name == names[i]) return static_cast<E>(i);
  return std::nullopt;
}

constexpr std::array<const char*, 7> kHeights = {"low", "belly", "chest", "heart", "shoulder", "face", "high"};
constexpr std::array<const char*, 5> kLaterals = {"across", "centre", "near", "side", "periphery"};
constexpr std::array<const char*, 3> kDepths = {"close", "near", "far"};
constexpr std::array<const char*, 6> kPalms = {"down", "up", "forward", "inward", "body", "outward"};
constexpr std::array<const char*, 7> kTowards = {"natural", "out", "in", "up", "down", "forward", "back"};
constexpr std::array<const char*, 10> kShapes = {"relaxed", "open", "spread", "fist", "point",
                                                 "two", "three", "four", "thumbs_up", "chop"};

// A hand shape as curls in [0, 1] (0 straight, 1 fully bent towards the palm) of the index,
// middle, ring and little fingers, the thumb's curl and how far it crosses over the palm, and
// how far the fingers fan apart.
constexpr std::array<FingerCurls, 10> kShapeCurls = {{
    {{0.25, 0.3, 0.35, 0.4}, 0.2, 0.1, 0.2},  // relaxed
    {{0.05, 0.05, 0.05, 0.05}, 0.05, 0.0, 0.3},  // open
    {{0.0, 0.0, 0.0, 0.0}, 0.0, 0.0, 1.0},  // spread
    {{1.0, 1.0, 1.0, 1.0}, 0.8, 0.7, 0.0},  // fist
    {{0.0, 1.0, 1.0, 1.0}, 0.7, 0.6, 0.0},  // point
    {{0.0, 0.0, 1.0, 1.0}, 0.7, 0.6, 0.5},  // two
    {{0.0, 0.0, 0.0, 1.0}, 0.7, 0.6, 0.5},  // three
    {{0.0, 0.0, 0.0, 0.0}, 1.0, 1.0, 0.5},  // four
    {{1.0, 1.0, 1.0, 1.0}, 0.0, 0.0, 0.0},  // thumbs_up
    {{0.0, 0.0, 0.0, 0.0}, 0.3, 0.3, 0.0},  // chop
}};
// The bend of each finger joint at curl 1 (proximal, intermediate, distal), and the fan of
// each finger at spread 1 (towards the thumb positive).
constexpr std::array<double, 3> kCurlDegrees = {85.0, 100.0, 65.0};
constexpr std::array<double, 4> kSpreadDegrees = {10.0, 0.0, -8.0, -16.0};

struct SideBones {
  Bone upper, lower, hand;
  std::array<std::array<Bone, 3>, 4> fingers;  // index, middle, ring, little
  std::array<Bone, 3> thumb;
};
SideBones side_bones(Side side) {
  if (side == Side::left)
    return {Bone::left_upper_arm, Bone::left_lower_arm, Bone::left_hand,
            {{{Bone::left_index_proximal, Bone::left_index_intermediate, Bone::left_index_distal},
              {Bone::left_middle_proximal, Bone::left_middle_intermediate, Bone::left_middle_distal},
              {Bone::left_ring_proximal, Bone::left_ring_intermediate, Bone::left_ring_distal},
              {Bone::left_little_proximal, Bone::left_little_intermediate, Bone::left_little_distal}}},
            {Bone::left_thumb_metacarpal, Bone::left_thumb_proximal, Bone::left_thumb_distal}};
  return {Bone::right_upper_arm, Bone::right_lower_arm, Bone::right_hand,
          {{{Bone::right_index_proximal, Bone::right_index_intermediate, Bone::right_index_distal},
            {Bone::right_middle_proximal, Bone::right_middle_intermediate, Bone::right_middle_distal},
            {Bone::right_ring_proximal, Bone::right_ring_intermediate, Bone::right_ring_distal},
            {Bone::right_little_proximal, Bone::right_little_intermediate, Bone::right_little_distal}}},
          {Bone::right_thumb_metacarpal, Bone::right_thumb_proximal, Bone::right_thumb_distal}};
}

double sign(Side side) { return side == Side::left ? 1.0 : -1.0; }  // the left side is +X

std::size_t u(int i) { return static_cast<std::size_t>(i); }

// The hand's frame at rest, in world space: along the fingers, out of the palm, towards the
// thumb's side.
struct HandFrame {
  Vec3 fingers, palm, thumb_side;
};
HandFrame rest_hand_frame(const GestureSpace& space, Side side,
                          const std::vector<motion::Transform>& rest) {
  const auto& bones = space.bones();
  const SideBones b = side_bones(side);
  const Vec3 wrist = rest[u(bones.require(b.hand))].position;
  const auto middle = bones.find(b.fingers[1][0]);
  const auto index = bones.find(b.fingers[0][0]);
  const auto little = bones.find(b.fingers[3][0]);
  HandFrame frame;
  // Without fingers: along the forearm, palm down, thumb forwards (a T-pose's hand).
  frame.fingers = middle ? (rest[u(*middle)].position - wrist).normalized()
                         : (wrist - rest[u(bones.require(b.lower))].position).normalized();
  frame.thumb_side = index && little
                         ? Vec3(rest[u(*index)].position - rest[u(*little)].position)
                         : Vec3(Vec3::UnitZ());
  frame.thumb_side = (frame.thumb_side - frame.thumb_side.dot(frame.fingers) * frame.fingers).normalized();
  // Fingers x thumb side points out of the left palm, thumb side x fingers out of the right.
  frame.palm = side == Side::left ? frame.fingers.cross(frame.thumb_side)
                                  : frame.thumb_side.cross(frame.fingers);
  return frame;
}

// The palm's direction and the fingers' for each Palm, on one side (+Z faces the listener).
std::pair<Vec3, Vec3> palm_and_fingers(Palm palm, Side side) {
  const double s = sign(side);
  switch (palm) {
    case Palm::down: return {-Vec3::UnitY(), Vec3(s * 0.25, 0.0, 1.0).normalized()};
    case Palm::up: return {Vec3::UnitY(), Vec3(s * 0.25, 0.0, 1.0).normalized()};
    case Palm::forward: return {Vec3::UnitZ(), Vec3(s * 0.15, 1.0, 0.0).normalized()};
    case Palm::inward: return {Vec3(-s, 0.0, 0.0), Vec3::UnitZ()};
    case Palm::body: return {-Vec3::UnitZ(), Vec3(-s, 0.35, 0.0).normalized()};
    case Palm::outward: return {Vec3(s, 0.0, 0.0), Vec3::UnitZ()};
  }
  return {-Vec3::UnitY(), Vec3::UnitZ()};
}

}  // namespace

Quat joint_turn(const Quat& rest_world, const Vec3& axis, double radians) {
  return rest_world.conjugate() * Quat(Eigen::AngleAxisd(radians, axis.normalized())) * rest_world;
}

std::optional<Height> height_named(std::string_view name) { return named<Height>(name, kHeights); }
std::optional<Lateral> lateral_named(std::string_view name) { return named<Lateral>(name, kLaterals); }
std::optional<Depth> depth_named(std::string_view name) { return named<Depth>(name, kDepths); }
std::optional<Palm> palm_named(std::string_view name) { return named<Palm>(name, kPalms); }
std::optional<HandShape> hand_shape_named(std::string_view name) { return named<HandShape>(name, kShapes); }
std::optional<Towards> towards_named(std::string_view name) { return named<Towards>(name, kTowards); }

GestureSpace::GestureSpace(const motion::Skeleton& skeleton, const motion::BoneMap& bones)
    : skeleton_(skeleton),
      bones_(bones),
      rest_(skeleton.rest_pose()),
      rest_world_(motion::forward_kinematics(skeleton, rest_)) {
  const auto& rest = rest_world_;
  auto at = [&](Bone bone) { return rest[u(bones.require(bone))].position; };
  const Vec3 hips = at(Bone::hips), head = at(Bone::head);
  const Vec3 chest = bones.find(Bone::upper_chest) ? at(Bone::upper_chest) : at(Bone::chest);
  const Vec3 shoulder = at(Bone::left_upper_arm);
  arm_length_ = (at(Bone::left_lower_arm) - shoulder).norm() +
                (at(Bone::left_hand) - at(Bone::left_lower_arm)).norm();
  if (!(arm_length_ > 0.0)) fail("gesture space: the skeleton's arms have no length");
  shoulder_x_ = std::abs(shoulder.x() - hips.x());
  chest_front_z_ = chest.z();
  heights_[0] = hips.y();
  heights_[1] = hips.y() + 0.45 * (chest.y() - hips.y());
  heights_[2] = chest.y();
  heights_[3] = (chest.y() + shoulder.y()) / 2.0;  // the middle of the sternum: a hand on the heart
  heights_[4] = shoulder.y();
  heights_[5] = head.y() + 0.1 * arm_length_;
  heights_[6] = head.y() + 0.4 * arm_length_;
}

Vec3 GestureSpace::wrist_position(Side side, const WristTarget& target) const {
  static constexpr double kLateral[] = {-0.35, 0.12, 0.55, 1.2};  // of the shoulder's distance
  static constexpr double kDepth[] = {0.25, 0.4, 0.65};           // of the arm's length
  const auto lateral = static_cast<std::size_t>(target.lateral);
  const double x = target.lateral == Lateral::periphery ? shoulder_x_ + 0.5 * arm_length_
                                                          : kLateral[lateral] * shoulder_x_;
  return {sign(side) * x, heights_[static_cast<std::size_t>(target.height)],
          chest_front_z_ + kDepth[static_cast<std::size_t>(target.depth)] * arm_length_};
}

FingerCurls curls_of(HandShape shape) { return kShapeCurls[static_cast<std::size_t>(shape)]; }

HandState hand_state(const GestureSpace& space, Side side, const HandPose& hand) {
  const HandFrame from = rest_hand_frame(space, side, space.rest_world());
  auto [palm, fingers] = palm_and_fingers(hand.palm, side);
  if (hand.towards != Towards::natural) {
    const double s = sign(side);
    const auto direction = [s](Towards towards) -> Vec3 {
      switch (towards) {
        case Towards::out: return Vec3(s, 0.0, 0.15).normalized();
        case Towards::in: return Vec3(-s, 0.0, 0.15).normalized();
        case Towards::up: return Vec3(0.0, 1.0, 0.1).normalized();
        case Towards::down: return Vec3(0.0, -1.0, 0.15).normalized();
        case Towards::forward: return Vec3::UnitZ();
        case Towards::back: return Vec3(0.0, 0.3, -1.0).normalized();
        case Towards::natural: break;
      }
      return Vec3::Zero();
    };
    fingers = direction(hand.towards) + direction(hand.towards_also);
    fingers.normalize();
    // The palm as near its named way as the fingers allow; if that way is along the fingers,
    // the palm faces down, or the listener for fingers that point up or down.
    Vec3 across = palm - palm.dot(fingers) * fingers;
    if (across.norm() < 0.2) {
      const Vec3 fallback = std::abs(fingers.y()) > 0.7 ? Vec3(Vec3::UnitZ()) : Vec3(-Vec3::UnitY());
      across = fallback - fallback.dot(fingers) * fingers;
    }
    palm = across.normalized();
  }
  fingers = (fingers - fingers.dot(palm) * palm).normalized();
  // The rotation taking the hand's rest frame onto the wanted one, in world space.
  Eigen::Matrix3d a, t;
  a << from.fingers, from.palm, from.fingers.cross(from.palm);
  t << fingers, palm, fingers.cross(palm);
  return {space.wrist_position(side, hand.wrist), Quat(t * a.transpose()).normalized(),
          curls_of(hand.shape)};
}

HandState blend(const HandState& a, const HandState& b, double s) {
  HandState out;
  out.wrist = a.wrist + s * (b.wrist - a.wrist);
  out.turn = a.turn.slerp(s, b.turn).normalized();
  for (std::size_t f = 0; f < 4; ++f)
    out.curls.fingers[f] = a.curls.fingers[f] + s * (b.curls.fingers[f] - a.curls.fingers[f]);
  out.curls.thumb_curl = a.curls.thumb_curl + s * (b.curls.thumb_curl - a.curls.thumb_curl);
  out.curls.thumb_across = a.curls.thumb_across + s * (b.curls.thumb_across - a.curls.thumb_across);
  out.curls.spread = a.curls.spread + s * (b.curls.spread - a.curls.spread);
  return out;
}

Vec3 apply_hand(const GestureSpace& space, Side side, const HandState& hand, motion::Pose& pose) {
  const motion::Skeleton& skeleton = space.skeleton();
  const motion::BoneMap& bones = space.bones();
  const SideBones b = side_bones(side);
  const motion::TwoBoneChain chain{bones.require(b.upper), bones.require(b.lower),
                                   bones.require(b.hand)};
  // From the arm's rest, so the elbow's swivel comes from the hint, not from the last pose.
  for (int j : {chain.upper, chain.lower, chain.end})
    pose.rotations[u(j)] = space.rest().rotations[u(j)];
  std::vector<motion::Transform> world = motion::forward_kinematics(skeleton, pose);
  // A relaxed elbow hangs down and out, a little back: out enough that a forearm reaching across
  // the belly passes in front of the body, not through its side.
  const Vec3 pole(sign(side) * 0.75, -1.0, 0.0);
  const Vec3 reached = motion::solve_two_bone_ik(skeleton, world, chain, hand.wrist, pole, pose);
  const Quat hand_world = (hand.turn * space.rest_world()[u(chain.end)].rotation).normalized();
  world = motion::forward_kinematics(skeleton, pose);
  pose.rotations[u(chain.end)] = (world[u(chain.lower)].rotation.conjugate() * hand_world).normalized();
  pose_fingers(space, side, hand.curls, pose);
  return reached;
}

Vec3 pose_arm(const GestureSpace& space, Side side, const HandPose& hand, motion::Pose& pose) {
  return apply_hand(space, side, hand_state(space, side, hand), pose);
}

void pose_fingers(const GestureSpace& space, Side side, HandShape shape, motion::Pose& pose) {
  pose_fingers(space, side, curls_of(shape), pose);
}

void pose_fingers(const GestureSpace& space, Side side, const FingerCurls& curls,
                  motion::Pose& pose) {
  const motion::BoneMap& bones = space.bones();
  const SideBones b = side_bones(side);
  const motion::Pose& rest = space.rest();
  const auto& rest_world = space.rest_world();
  const HandFrame frame = rest_hand_frame(space, side, rest_world);
  // Curling turns a finger from along the hand towards the palm; fanning towards the thumb.
  const Vec3 curl_axis = frame.fingers.cross(frame.palm);
  const Vec3 spread_axis = frame.fingers.cross(frame.thumb_side);
  for (std::size_t f = 0; f < 4; ++f)
    for (std::size_t k = 0; k < 3; ++k) {
      const auto joint = bones.find(b.fingers[f][k]);
      if (!joint) continue;
      const Quat& rest_world_rotation = rest_world[u(*joint)].rotation;
      Quat delta = joint_turn(rest_world_rotation, curl_axis, curls.fingers[f] * kCurlDegrees[k] * kDegrees);
      if (k == 0)
        delta = joint_turn(rest_world_rotation, spread_axis, curls.spread * kSpreadDegrees[f] * kDegrees) * delta;
      pose.rotations[u(*joint)] = (rest.rotations[u(*joint)] * delta).normalized();
    }
  // The thumb: its base swings across the palm (about the fingers' direction), its two outer
  // joints curl about the axis across the thumb.
  const auto base = bones.find(b.thumb[0]);
  if (!base) return;
  const auto next = bones.find(b.thumb[1]);
  const Vec3 thumb_direction =
      next ? Vec3((rest_world[u(*next)].position - rest_world[u(*base)].position).normalized())
           : frame.thumb_side;
  const Vec3 thumb_curl_axis = thumb_direction.cross(frame.palm);
  const double across = sign(side) * curls.thumb_across * 40.0 * kDegrees;
  pose.rotations[u(*base)] =
      (rest.rotations[u(*base)] * joint_turn(rest_world[u(*base)].rotation, frame.fingers, across)).normalized();
  const double thumb_angles[] = {50.0, 60.0};
  for (std::size_t k = 1; k < 3; ++k) {
    const auto joint = bones.find(b.thumb[k]);
    if (!joint) continue;
    pose.rotations[u(*joint)] =
        (rest.rotations[u(*joint)] *
         joint_turn(rest_world[u(*joint)].rotation, thumb_curl_axis, curls.thumb_curl * thumb_angles[k - 1] * kDegrees))
            .normalized();
  }
}

}  // namespace orate::body
