// Retargeting between humanoid skeletons by rest-pose alignment.
//
//   using namespace orate::motion;
//   Clip source = read_bvh("zeggs_take.bvh");
//   Skeleton avatar = ...;                                  // e.g. Mixamo names, metres, Y-up
//   Clip on_avatar = retarget(source, map_bones(source.skeleton),
//                             avatar, map_bones(avatar));
//
//   // The same with the steps exposed (to retarget many clips of one source skeleton):
//   HumanoidReference from = prepare_humanoid(source, map_bones(source.skeleton));
//   HumanoidReference to = prepare_humanoid(avatar, map_bones(avatar), avatar.rest_pose());
//   Retargeter retargeter(from, to);
//   Pose pose = retargeter.retarget(source.frames[0]);
//
// Method. Each skeleton is first brought into the same canonical T-pose in its own world
// (make_t_pose): upright along its up axis, facing the nearest world axis, trunk and neck
// vertical, arms and fingers straight out to the sides, legs straight down, feet forward. Only
// the swing of each bone is changed (the smallest rotation that points it), so twist stays as
// the reference pose has it (for a captured reference frame, prepare_humanoid(clip) sets the
// arms' and legs' twist from their elbow and knee hinges instead). Then, per mapped bone, the
// source's world rotation relative to its T-pose is applied to the target's T-pose rotation
// (after turning from the source's world axes to the target's): G_t = B * G_s * Ts^-1 * B^-1 * Tt. Target joints with no mapped source bone
// keep their T-pose rotation relative to their parent. The hips' world position is the
// source's, turned by B and scaled by the ratio of leg lengths, so a shorter target keeps its
// feet on the ground (the floor is the plane through the world origin normal to the up axis).
#pragma once

#include "orate/motion/bone_map.hpp"
#include "orate/motion/skeleton.hpp"

namespace orate::motion {

// The world axis (+-X, +-Y or +-Z) closest to the hips-to-head direction of a pose, or averaged
// over a clip's frames.
Vec3 detect_up_axis(const Skeleton& skeleton, const BoneMap& bones, const Pose& pose);
Vec3 detect_up_axis(const Clip& clip, const BoneMap& bones);

// True when the pose stands along `up`: hips-to-head within 30 degrees of it, the hip joints
// side by side (their axis within 30 degrees of horizontal) and both legs pointing down.
bool is_upright(const Skeleton& skeleton, const BoneMap& bones, const Pose& pose, const Vec3& up);

// The canonical T-pose reached from `reference` by swinging the mapped bones (see above).
// Throws orate::Error when a required bone is unmapped or the facing cannot be found.
Pose make_t_pose(const Skeleton& skeleton, const BoneMap& bones, const Pose& reference,
                 const Vec3& up);

// One skeleton ready for retargeting.
struct HumanoidReference {
  Skeleton skeleton;
  BoneMap bones;
  Vec3 up = Vec3::UnitY();  // world up of the skeleton's clips
  Pose t_pose;              // from make_t_pose
  Mat3 body_axes = Mat3::Identity();  // T-pose left, up, forward as columns, in world axes
  double leg_length = 0.0;
};

// From an explicit reference pose (normally the rest pose of a T-posed avatar). `up` defaults
// to detect_up_axis on the reference pose.
HumanoidReference prepare_humanoid(const Skeleton& skeleton, const BoneMap& bones,
                                   const Pose& reference, std::optional<Vec3> up = std::nullopt);

enum class ReferencePose {
  automatic,    // the rest pose when it is upright (is_upright), otherwise the first frame
  rest_pose,    // all rotations zero, the offsets as the HIERARCHY gives them
  first_frame,  // the clip's first frame (for rigs whose rest pose is not a standing pose)
};

// From a clip: up detected over its frames, reference chosen as `reference` says. When the
// reference is the first frame, each limb whose hinge the clip bends enough to measure (elbows,
// knees) is turned about its length so that it flexes the canonical way (elbows forward, knees
// backward) rather than keeping the frame's twist, which varies from take to take.
HumanoidReference prepare_humanoid(const Clip& clip, const BoneMap& bones,
                                   ReferencePose reference = ReferencePose::automatic);

class Retargeter {
 public:
  // Throws orate::Error when either side lacks a required bone.
  Retargeter(HumanoidReference source, HumanoidReference target);

  // A pose of the target skeleton for a pose of the source skeleton.
  Pose retarget(const Pose& source_pose) const;
  // Every frame, at the source's frame rate, on the target skeleton.
  Clip retarget(const Clip& source_clip) const;

  double root_scale() const { return root_scale_; }  // target leg length / source leg length
  const Mat3& basis() const { return basis_; }       // source world axes -> target world axes
  const HumanoidReference& source() const { return source_; }
  const HumanoidReference& target() const { return target_; }

 private:
  HumanoidReference source_;
  HumanoidReference target_;
  Mat3 basis_;
  Quat basis_rotation_;
  double root_scale_ = 1.0;
  std::vector<Transform> source_t_world_;
  std::vector<Transform> target_t_world_;
  std::vector<int> source_joint_for_target_;  // per target joint: mapped source joint or -1
  int target_hips_ = -1;
  int source_hips_ = -1;
};

struct RetargetOptions {
  ReferencePose source_reference = ReferencePose::automatic;
  // The target's reference (its rest pose when unset: avatars are authored in a T- or A-pose).
  std::optional<Pose> target_reference;
  // The target's up axis (detected from its reference pose when unset).
  std::optional<Vec3> target_up;
};

// Convenience: prepare both sides and retarget every frame.
Clip retarget(const Clip& source, const BoneMap& source_bones, const Skeleton& target,
              const BoneMap& target_bones, const RetargetOptions& options = {});

}  // namespace orate::motion
