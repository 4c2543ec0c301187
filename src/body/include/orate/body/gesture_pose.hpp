// Posing a humanoid for an authored gesture: a wrist placed in the body-relative gesture space
// (McNeill's centre / periphery, low / high, close / far), the palm turned to face a named
// direction, and the fingers in a named hand shape. The gesture realiser (docs/gestures.md)
// interpolates such key poses over a gesture's phases.
//
//   using namespace orate::body;
//   GestureSpace space(skeleton, bones);           // from the skeleton's rest pose
//   HandPose right{.wrist = {Height::chest, Lateral::centre, Depth::near},
//                  .palm = Palm::up, .shape = HandShape::open};
//   motion::Pose pose = skeleton.rest_pose();
//   pose_arm(space, Side::right, right, pose);     // IK for the arm, then hand and fingers
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "orate/motion/bone_map.hpp"
#include "orate/motion/skeleton.hpp"

namespace orate::body {

enum class Side { left, right };

// Wrist heights, from the hips to above the head (heart: halfway from chest to shoulder, where
// a hand laid on the chest reads as on it).
enum class Height { low, belly, chest, heart, shoulder, face, high };
// Sideways, on the hand's own side: across the midline, at it, halfway to the shoulder, in line
// with the shoulder, out beyond it.
enum class Lateral { across, centre, near, side, periphery };
// In front of the chest: close to it, a comfortable middle, arm nearly extended.
enum class Depth { close, near, far };

// Where the palm faces (the listener is in front, +Z).
enum class Palm { down, up, forward, inward, body, outward };

// Finger configurations of the gesture lexicons.
enum class HandShape { relaxed, open, spread, fist, point, two, three, four, thumbs_up, chop };

std::optional<Height> height_named(std::string_view name);
std::optional<Lateral> lateral_named(std::string_view name);
std::optional<Depth> depth_named(std::string_view name);
std::optional<Palm> palm_named(std::string_view name);
std::optional<HandShape> hand_shape_named(std::string_view name);

struct WristTarget {
  Height height = Height::belly;
  Lateral lateral = Lateral::near;
  Depth depth = Depth::near;
};

// Where the fingers point, when a gesture needs it (pointing sideways, down, over the
// shoulder); `natural` lets the palm decide (forward for most palms, up for `forward`). Out and
// in are side-relative, like Lateral.
enum class Towards { natural, out, in, up, down, forward, back };
std::optional<Towards> towards_named(std::string_view name);

struct HandPose {
  WristTarget wrist;
  Palm palm = Palm::inward;
  HandShape shape = HandShape::relaxed;
  // With a direction, the fingers point there and the palm turns as near its named way as that
  // allows; with a second one ("forward in"), halfway between the two, so a point at the listener
  // slants across the body and reads from a camera in front (docs/gestures.md).
  Towards towards = Towards::natural;
  Towards towards_also = Towards::natural;
};

// A hand's configuration as numbers, so key poses can be blended over time: where the wrist is,
// how the hand is turned from its rest (a world-space rotation), and the finger curls in [0, 1]
// (index, middle, ring, little; the thumb's curl and crossing; the fingers' fan).
struct FingerCurls {
  std::array<double, 4> fingers{};
  double thumb_curl = 0.0, thumb_across = 0.0, spread = 0.0;
};
FingerCurls curls_of(HandShape shape);

struct HandState {
  motion::Vec3 wrist = motion::Vec3::Zero();
  motion::Quat turn = motion::Quat::Identity();
  FingerCurls curls;
};

// A turn by `radians` about a world-space `axis` (at rest) as the change of a joint's local
// rotation from its rest: rest_world⁻¹ · turn · rest_world, so the same numbers pose skeletons
// whatever their joints' local axes. Apply it after the joint's rest rotation.
motion::Quat joint_turn(const motion::Quat& rest_world, const motion::Vec3& axis, double radians);

// The gesture space of one skeleton, measured at its rest pose (which must be a T-pose or an
// A-pose standing up +Y and facing +Z, as motion::default_skeleton and the avatars are).
class GestureSpace {
 public:
  // Throws orate::Error when the bone map lacks the spine, arm or hand bones.
  GestureSpace(const motion::Skeleton& skeleton, const motion::BoneMap& bones);

  // The world position (rest-pose body frame) of a wrist target for one side.
  motion::Vec3 wrist_position(Side side, const WristTarget& target) const;
  double arm_length() const { return arm_length_; }
  const motion::Skeleton& skeleton() const { return skeleton_; }
  const motion::BoneMap& bones() const { return bones_; }
  const motion::Pose& rest() const { return rest_; }
  const std::vector<motion::Transform>& rest_world() const { return rest_world_; }

 private:
  const motion::Skeleton& skeleton_;
  const motion::BoneMap& bones_;
  motion::Pose rest_;
  std::vector<motion::Transform> rest_world_;
  double arm_length_ = 0.0;
  double shoulder_x_ = 0.0;      // the shoulder joint's distance from the midline
  double chest_front_z_ = 0.0;   // z of the chest joint
  double heights_[7] = {};       // per Height
};

// The state a key pose asks for, and the blend of two (s in [0, 1]: the wrist and curls
// linearly, the turn by slerp).
HandState hand_state(const GestureSpace& space, Side side, const HandPose& hand);
HandState blend(const HandState& a, const HandState& b, double s);

// Poses one arm in `pose` for a hand state: as pose_arm, with the wrist, turn and curls given.
motion::Vec3 apply_hand(const GestureSpace& space, Side side, const HandState& hand,
                        motion::Pose& pose);

// Poses one arm in `pose` (the spine as it is there): the shoulder and elbow by two-bone IK so
// the wrist reaches the target (the elbow hanging down and out, as a relaxed arm does), then the
// hand turned so its palm faces `hand.palm`, then the fingers in `hand.shape`. Returns the
// wrist's world position reached.
motion::Vec3 pose_arm(const GestureSpace& space, Side side, const HandPose& hand,
                      motion::Pose& pose);

// Only the fingers (and thumb) of one hand, as local rotations of their joints in `pose`;
// fingers the skeleton lacks are skipped.
void pose_fingers(const GestureSpace& space, Side side, HandShape shape, motion::Pose& pose);
void pose_fingers(const GestureSpace& space, Side side, const FingerCurls& curls,
                  motion::Pose& pose);

}  // namespace orate::body
