#include "orate/motion/retarget.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "orate/core/error.hpp"
#include "orate/motion/analysis.hpp"

namespace orate::motion {

namespace {

using enum Bone;

const Vec3& position_of(const std::vector<Transform>& world, int joint) {
  return world[static_cast<std::size_t>(joint)].position;
}

void require_humanoid(const BoneMap& bones, std::string_view who) {
  const auto missing = missing_required_bones(bones);
  if (missing.empty()) return;
  std::string list;
  for (Bone bone : missing) {
    if (!list.empty()) list += ", ";
    list += bone_name(bone);
  }
  fail("{}: the bone map lacks required bones: {}", who, list);
}

// The signed world axis nearest `v`.
Vec3 snap_to_axis(const Vec3& v) {
  Eigen::Index axis = 0;
  v.cwiseAbs().maxCoeff(&axis);
  Vec3 out = Vec3::Zero();
  out[axis] = v[axis] < 0.0 ? -1.0 : 1.0;
  return out;
}

// The top of the trunk: the highest mapped bone of the spine chain, for hips-to-head directions.
int trunk_top(const BoneMap& bones) {
  for (Bone bone : {head, neck, upper_chest, chest}) {
    if (auto joint = bones.find(bone)) return *joint;
  }
  return bones.require(spine);
}

// Left-right axis of the body in a pose: between the hip joints, else between the upper arms.
Vec3 body_left(const std::vector<Transform>& world, const BoneMap& bones) {
  Vec3 left = position_of(world, bones.require(left_upper_leg)) -
              position_of(world, bones.require(right_upper_leg));
  if (left.norm() < 1e-9)
    left = position_of(world, bones.require(left_upper_arm)) -
           position_of(world, bones.require(right_upper_arm));
  return left;
}

// The bones a bone points at in the T-pose, nearest first.
std::vector<Bone> aim_candidates(Bone bone) {
  switch (bone) {
    case spine: return {chest, upper_chest, neck, head};
    case chest: return {upper_chest, neck, head};
    case upper_chest: return {neck, head};
    case neck: return {head};
    case left_hand: return {left_middle_proximal, left_index_proximal, left_ring_proximal,
                            left_little_proximal};
    case right_hand: return {right_middle_proximal, right_index_proximal, right_ring_proximal,
                             right_little_proximal};
    default: break;
  }
  if (bone == head || is_finger(bone)) {
    // The next bone along the finger, when there is one.
    for (Bone other : all_bones()) {
      if (canonical_parent(other) == bone) return {other};
    }
    return {};
  }
  for (Bone other : all_bones()) {
    if (canonical_parent(other) == bone && !is_finger(other)) return {other};
  }
  return {};
}

enum class Aim { none, up, down, side, foot };

Aim aim_of(Bone bone) {
  switch (bone) {
    case hips: return Aim::none;  // turned as a whole, see make_t_pose
    case spine:
    case chest:
    case upper_chest:
    case neck:
    case head: return Aim::up;
    case left_upper_leg:
    case left_lower_leg:
    case right_upper_leg:
    case right_lower_leg: return Aim::down;
    case left_foot:
    case right_foot: return Aim::foot;
    case left_toes:
    case right_toes: return Aim::none;
    default: break;
  }
  if (is_finger(bone)) {
    const bool thumb = (bone >= left_thumb_metacarpal && bone <= left_thumb_distal) ||
                       (bone >= right_thumb_metacarpal && bone <= right_thumb_distal);
    return thumb ? Aim::none : Aim::side;  // the thumb's rest direction varies too much by rig
  }
  return Aim::side;  // shoulders, arms, hands
}

bool is_left(Bone bone) {
  const int i = static_cast<int>(bone);
  return (i >= static_cast<int>(left_shoulder) && i <= static_cast<int>(left_hand)) ||
         (i >= static_cast<int>(left_upper_leg) && i <= static_cast<int>(left_toes)) ||
         (i >= static_cast<int>(left_thumb_metacarpal) && i <= static_cast<int>(left_little_distal));
}

struct TPose {
  Pose pose;
  Mat3 axes;  // left, up, forward
};

// Elbows and knees are hinges. In the canonical T-pose an elbow flexes forward (palms down) and
// a knee backward, so the hinge axis is bone direction x flex direction.
struct Hinge {
  Bone upper;
  Bone lower;
  Bone end;
  double flex;  // +1: flexes towards forward, -1: towards backward
};
constexpr std::array<Hinge, 4> kHinges = {{{left_upper_arm, left_lower_arm, left_hand, 1.0},
                                           {right_upper_arm, right_lower_arm, right_hand, 1.0},
                                           {left_upper_leg, left_lower_leg, left_foot, -1.0},
                                           {right_upper_leg, right_lower_leg, right_foot, -1.0}}};

// Per hinge of kHinges: its axis in the upper bone's local frame, when the clip bends it enough
// to tell (at least kMinBentFrames frames bent by kMinBendDegrees or more, about a consistent
// axis).
using HingeAxes = std::array<std::optional<Vec3>, kHinges.size()>;

HingeAxes measure_hinge_axes(const Clip& clip, const BoneMap& bones) {
  constexpr double kMinBendDegrees = 20.0;
  constexpr int kMinBentFrames = 10;
  constexpr double kMinConsistency = 0.8;  // length of the mean unit axis
  const double min_sine = std::sin(kMinBendDegrees * std::numbers::pi / 180.0);
  std::array<Vec3, kHinges.size()> sums;
  sums.fill(Vec3::Zero());
  std::array<int, kHinges.size()> counts{};
  std::vector<Transform> world;
  for (const Pose& pose : clip.frames) {
    forward_kinematics(clip.skeleton, pose, world);
    for (std::size_t k = 0; k < kHinges.size(); ++k) {
      const int upper = bones.require(kHinges[k].upper);
      const int lower = bones.require(kHinges[k].lower);
      const Quat to_local = world[static_cast<std::size_t>(upper)].rotation.conjugate();
      const Vec3 a = to_local * (position_of(world, lower) - position_of(world, upper));
      const Vec3 b = to_local * (position_of(world, bones.require(kHinges[k].end)) -
                                 position_of(world, lower));
      if (a.norm() < 1e-12 || b.norm() < 1e-12) continue;
      const Vec3 axis = a.normalized().cross(b.normalized());
      if (axis.norm() < min_sine) continue;
      sums[k] += axis.normalized();
      ++counts[k];
    }
  }
  HingeAxes out;
  for (std::size_t k = 0; k < kHinges.size(); ++k) {
    if (counts[k] >= kMinBentFrames && sums[k].norm() >= kMinConsistency * counts[k])
      out[k] = sums[k].normalized();
  }
  return out;
}

class TPoseBuilder {
 public:
  TPoseBuilder(const Skeleton& skeleton, const BoneMap& bones, const Pose& reference,
               const Vec3& up, const HingeAxes& hinges = {})
      : skeleton_(skeleton), bones_(bones), pose_(reference), up_(up.normalized()),
        hinges_(hinges) {
    check_pose(skeleton, reference, "T-pose reference");
    require_humanoid(bones, "T-pose");
    epsilon_ = 1e-6 * leg_length(skeleton, bones);
    refresh();
  }

  TPose build() {
    Vec3 left = body_left(world_, bones_);
    left -= up_ * left.dot(up_);
    if (left.norm() < epsilon_)
      fail("T-pose: the reference pose's hips or shoulders lie along the up axis; cannot find "
           "which way the body faces (give an upright reference pose)");
    Vec3 forward = left.normalized().cross(up_);
    const bool axis_aligned_up = up_.cwiseAbs().maxCoeff() > 0.999;
    if (axis_aligned_up) {
      forward = snap_to_axis(forward - up_ * forward.dot(up_));
    }
    forward.normalize();
    left_ = up_.cross(forward).normalized();
    forward_ = forward;

    turn_hips();
    for (Bone bone : all_bones()) {
      aim(bone);
      for (std::size_t k = 0; k < kHinges.size(); ++k) {
        // After the limb is straight and before the hand or foot is aimed.
        if (kHinges[k].lower == bone && hinges_[k]) twist_to_hinge(kHinges[k], *hinges_[k]);
      }
    }
    Mat3 axes;
    axes.col(0) = left_;
    axes.col(1) = up_;
    axes.col(2) = forward_;
    return {pose_, axes};
  }

 private:
  void refresh() { forward_kinematics(skeleton_, pose_, world_); }

  void set_world_rotation(int joint, const Quat& rotation) {
    const int parent = skeleton_.joint(joint).parent;
    const Quat parent_rotation =
        parent < 0 ? Quat::Identity() : world_[static_cast<std::size_t>(parent)].rotation;
    pose_.rotations[static_cast<std::size_t>(joint)] =
        (parent_rotation.conjugate() * rotation).normalized();
    refresh();
  }

  // Hips of an upright reference: only turned about the up axis, so the hip joints' axis faces
  // the snapped direction (the pelvis keeps its tilt). Otherwise (a lying or tangled rest pose):
  // the rotation taking the measured trunk frame (up from hips to the top of the trunk, left
  // between the hip joints) onto the canonical one.
  void turn_hips() {
    const int hips_joint = bones_.require(hips);
    if (is_upright(skeleton_, bones_, pose_, up_)) {
      Vec3 left = body_left(world_, bones_);
      left -= up_ * left.dot(up_);
      const Quat yaw = Quat::FromTwoVectors(left.normalized(), left_);
      set_world_rotation(hips_joint, yaw * world_[static_cast<std::size_t>(hips_joint)].rotation);
      return;
    }
    const Vec3 measured_up = (position_of(world_, trunk_top(bones_)) -
                              position_of(world_, hips_joint)).normalized();
    const Vec3 measured_forward = body_left(world_, bones_).cross(measured_up).normalized();
    Mat3 measured;
    measured.col(1) = measured_up;
    measured.col(2) = measured_forward;
    measured.col(0) = measured_up.cross(measured_forward);
    Mat3 wanted;
    wanted.col(0) = left_;
    wanted.col(1) = up_;
    wanted.col(2) = forward_;
    const Quat turn(Mat3(wanted * measured.transpose()));
    set_world_rotation(hips_joint,
                       turn.normalized() * world_[static_cast<std::size_t>(hips_joint)].rotation);
  }

  std::optional<Vec3> aim_point(Bone bone, int joint) const {
    for (Bone candidate : aim_candidates(bone)) {
      if (auto target = bones_.find(candidate); target && skeleton_.is_ancestor(joint, *target) &&
                                                *target != joint)
        return position_of(world_, *target);
    }
    // No mapped bone to aim at: the joint's only child, or its End Site.
    const auto children = skeleton_.children(joint);
    if (children.size() == 1 && skeleton_.joint(children[0]).offset.norm() > epsilon_)
      return position_of(world_, children[0]);
    const auto& end_site = skeleton_.joint(joint).end_site;
    if (children.empty() && end_site && end_site->norm() > epsilon_)
      return world_[static_cast<std::size_t>(joint)].apply(*end_site);
    return std::nullopt;
  }

  void aim(Bone bone) {
    const Aim kind = aim_of(bone);
    if (kind == Aim::none) return;
    const auto joint = bones_.find(bone);
    if (!joint) return;
    const auto point = aim_point(bone, *joint);
    if (!point) return;
    const Vec3 current = *point - position_of(world_, *joint);
    if (current.norm() < epsilon_) return;
    Vec3 wanted;
    switch (kind) {
      case Aim::up: wanted = up_; break;
      case Aim::down: wanted = -up_; break;
      case Aim::side: wanted = is_left(bone) ? left_ : -left_; break;
      case Aim::foot: {
        // Forward, keeping the foot's pitch (ankle above the ball of the foot).
        const double height = current.dot(up_);
        const double reach = (current - up_ * height).norm();
        wanted = (forward_ * std::max(reach, epsilon_) + up_ * height).normalized();
        break;
      }
      case Aim::none: return;
    }
    const Quat swing = Quat::FromTwoVectors(current.normalized(), wanted);
    set_world_rotation(*joint, swing * world_[static_cast<std::size_t>(*joint)].rotation);
  }

  // Turns the straightened limb about its own direction so that the hinge (measured in the upper
  // bone's frame) lies along the canonical axis: the twist the reference pose had is replaced by
  // the one that makes the limb bend the canonical way.
  void twist_to_hinge(const Hinge& hinge, const Vec3& local_axis) {
    const int upper = bones_.require(hinge.upper);
    const Vec3 limb = position_of(world_, bones_.require(hinge.lower)) - position_of(world_, upper);
    if (limb.norm() < epsilon_) return;
    const Vec3 direction = limb.normalized();
    const Quat& rotation = world_[static_cast<std::size_t>(upper)].rotation;
    Vec3 axis = rotation * local_axis;
    axis -= direction * axis.dot(direction);
    // A hinge along the bone itself cannot be turned onto an axis across it.
    if (axis.norm() < 0.1) return;
    const Vec3 wanted = direction.cross(forward_ * hinge.flex);
    const double angle = std::atan2(direction.dot(axis.cross(wanted)), axis.dot(wanted));
    set_world_rotation(upper, Quat(Eigen::AngleAxisd(angle, direction)) * rotation);
  }

  const Skeleton& skeleton_;
  const BoneMap& bones_;
  Pose pose_;
  Vec3 up_;
  HingeAxes hinges_;
  Vec3 left_ = Vec3::UnitX();
  Vec3 forward_ = Vec3::UnitZ();
  double epsilon_ = 1e-9;
  std::vector<Transform> world_;
};

}  // namespace

Vec3 detect_up_axis(const Skeleton& skeleton, const BoneMap& bones, const Pose& pose) {
  const auto world = forward_kinematics(skeleton, pose);
  const Vec3 direction =
      position_of(world, trunk_top(bones)) - position_of(world, bones.require(hips));
  if (direction.norm() < 1e-12) fail("detect_up_axis: hips and head coincide");
  return snap_to_axis(direction);
}

Vec3 detect_up_axis(const Clip& clip, const BoneMap& bones) {
  if (clip.frames.empty()) fail("detect_up_axis: the clip has no frames");
  const int hips_joint = bones.require(hips);
  const int top = trunk_top(bones);
  // About a hundred frames spread over the clip are plenty for a direction.
  const int step = std::max(1, clip.frame_count() / 100);
  Vec3 sum = Vec3::Zero();
  std::vector<Transform> world;
  for (int f = 0; f < clip.frame_count(); f += step) {
    forward_kinematics(clip.skeleton, clip.frames[static_cast<std::size_t>(f)], world);
    const Vec3 d = position_of(world, top) - position_of(world, hips_joint);
    if (d.norm() > 1e-12) sum += d.normalized();
  }
  if (sum.norm() < 1e-9) fail("detect_up_axis: the clip has no consistent up direction");
  return snap_to_axis(sum);
}

bool is_upright(const Skeleton& skeleton, const BoneMap& bones, const Pose& pose, const Vec3& up) {
  const auto world = forward_kinematics(skeleton, pose);
  const Vec3 unit_up = up.normalized();
  const double cos30 = std::cos(std::numbers::pi / 6.0);
  const Vec3 trunk =
      position_of(world, trunk_top(bones)) - position_of(world, bones.require(hips));
  if (trunk.norm() < 1e-12 || trunk.normalized().dot(unit_up) < cos30) return false;
  const Vec3 left = body_left(world, bones);
  if (left.norm() < 1e-12 || std::abs(left.normalized().dot(unit_up)) > 0.5) return false;
  for (auto [upper, foot] : {std::pair{left_upper_leg, left_foot}, {right_upper_leg, right_foot}}) {
    const Vec3 leg = position_of(world, bones.require(foot)) - position_of(world, bones.require(upper));
    if (leg.norm() < 1e-12 || leg.normalized().dot(unit_up) > -cos30) return false;
  }
  return true;
}

Pose make_t_pose(const Skeleton& skeleton, const BoneMap& bones, const Pose& reference,
                 const Vec3& up) {
  return TPoseBuilder(skeleton, bones, reference, up).build().pose;
}

namespace {

HumanoidReference make_reference(const Skeleton& skeleton, const BoneMap& bones,
                                 const Pose& reference, const Vec3& up, const HingeAxes& hinges) {
  HumanoidReference out;
  out.skeleton = skeleton;
  out.bones = bones;
  out.up = up;
  TPose t_pose = TPoseBuilder(skeleton, bones, reference, out.up, hinges).build();
  out.t_pose = std::move(t_pose.pose);
  out.body_axes = t_pose.axes;
  out.leg_length = leg_length(skeleton, bones);
  return out;
}

}  // namespace

HumanoidReference prepare_humanoid(const Skeleton& skeleton, const BoneMap& bones,
                                   const Pose& reference, std::optional<Vec3> up) {
  require_humanoid(bones, "retarget");
  return make_reference(skeleton, bones, reference,
                        up ? up->normalized() : detect_up_axis(skeleton, bones, reference), {});
}

HumanoidReference prepare_humanoid(const Clip& clip, const BoneMap& bones,
                                   ReferencePose reference) {
  require_humanoid(bones, "retarget");
  if (clip.frames.empty()) fail("retarget: the source clip has no frames");
  const Vec3 up = detect_up_axis(clip, bones);
  const Pose rest = clip.skeleton.rest_pose();
  const bool use_rest =
      reference == ReferencePose::rest_pose ||
      (reference == ReferencePose::automatic && is_upright(clip.skeleton, bones, rest, up));
  if (use_rest) return make_reference(clip.skeleton, bones, rest, up, {});
  // A captured frame is no authored T-pose: its limbs' twist (arms hanging turned in, say) is
  // arbitrary and differs from take to take, so the clip's elbow and knee hinges set it.
  return make_reference(clip.skeleton, bones, clip.frames.front(), up,
                        measure_hinge_axes(clip, bones));
}

Retargeter::Retargeter(HumanoidReference source, HumanoidReference target)
    : source_(std::move(source)), target_(std::move(target)) {
  require_humanoid(source_.bones, "retarget source");
  require_humanoid(target_.bones, "retarget target");
  basis_ = target_.body_axes * source_.body_axes.transpose();
  basis_rotation_ = Quat(basis_).normalized();
  root_scale_ = target_.leg_length / source_.leg_length;
  source_t_world_ = forward_kinematics(source_.skeleton, source_.t_pose);
  target_t_world_ = forward_kinematics(target_.skeleton, target_.t_pose);
  source_joint_for_target_.assign(static_cast<std::size_t>(target_.skeleton.size()), -1);
  for (Bone bone : all_bones()) {
    const auto from = source_.bones.find(bone);
    const auto to = target_.bones.find(bone);
    if (from && to) source_joint_for_target_[static_cast<std::size_t>(*to)] = *from;
  }
  source_hips_ = source_.bones.require(Bone::hips);
  target_hips_ = target_.bones.require(Bone::hips);
}

Pose Retargeter::retarget(const Pose& source_pose) const {
  const auto source_world = forward_kinematics(source_.skeleton, source_pose);
  const Skeleton& skeleton = target_.skeleton;
  Pose out = target_.t_pose;
  std::vector<Transform> world(static_cast<std::size_t>(skeleton.size()));
  const Quat basis_inverse = basis_rotation_.conjugate();
  for (int j = 0; j < skeleton.size(); ++j) {
    const auto ju = static_cast<std::size_t>(j);
    const int parent = skeleton.joint(j).parent;
    const Transform parent_world =
        parent < 0 ? Transform{} : world[static_cast<std::size_t>(parent)];
    const int s = source_joint_for_target_[ju];
    if (s >= 0) {
      const auto su = static_cast<std::size_t>(s);
      const Quat delta = source_world[su].rotation * source_t_world_[su].rotation.conjugate();
      const Quat wanted = basis_rotation_ * delta * basis_inverse * target_t_world_[ju].rotation;
      out.rotations[ju] = (parent_world.rotation.conjugate() * wanted).normalized();
    }
    if (j == target_hips_) {
      const Vec3 wanted = basis_ * position_of(source_world, source_hips_) * root_scale_;
      out.translations[ju] = parent_world.rotation.conjugate() * (wanted - parent_world.position);
    }
    world[ju].rotation = parent_world.rotation * out.rotations[ju];
    world[ju].position = parent_world.position + parent_world.rotation * out.translations[ju];
  }
  return out;
}

Clip Retargeter::retarget(const Clip& source_clip) const {
  Clip out;
  out.skeleton = target_.skeleton;
  out.frame_rate = source_clip.frame_rate;
  out.frames.reserve(source_clip.frames.size());
  for (const Pose& pose : source_clip.frames) out.frames.push_back(retarget(pose));
  return out;
}

Clip retarget(const Clip& source, const BoneMap& source_bones, const Skeleton& target,
              const BoneMap& target_bones, const RetargetOptions& options) {
  HumanoidReference from = prepare_humanoid(source, source_bones, options.source_reference);
  HumanoidReference to = prepare_humanoid(
      target, target_bones, options.target_reference ? *options.target_reference : target.rest_pose(),
      options.target_up);
  return Retargeter(std::move(from), std::move(to)).retarget(source);
}

}  // namespace orate::motion
