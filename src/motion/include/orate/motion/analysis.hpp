// Joint trajectories and motion strength over a clip: what the motion database measures.
//
//   using namespace orate::motion;
//   Clip clip = read_bvh("take.bvh");
//   BoneMap bones = map_bones(clip.skeleton);
//   std::vector<int> hands = {bones.require(Bone::left_hand), bones.require(Bone::right_hand)};
//   JointTrajectories where = joint_positions(clip, hands);           // world space
//   JointTrajectories speed = joint_velocities(where);                 // units per second
//   Vec3 left_hand_velocity_at_10 = speed.at(10, 0);
//   std::vector<double> strength = motion_strength(clip, bones);       // one value per frame
//
// Heading space (TrajectorySpace::heading) expresses positions relative to the hips' ground
// projection, turned so the character faces +Z with +Y up: poses from different places and
// facings of one take, or of different takes, compare directly there.
#pragma once

#include <span>
#include <vector>

#include "orate/motion/bone_map.hpp"
#include "orate/motion/skeleton.hpp"

namespace orate::motion {

// Positions or velocities of some joints over every frame of a clip, frame-major.
struct JointTrajectories {
  double frame_rate = 30.0;
  int frame_count = 0;
  std::vector<int> joints;   // joint indices, in the order of `values` within a frame
  std::vector<Vec3> values;  // values[frame * joints.size() + k] is joint k at `frame`

  int joint_count() const { return static_cast<int>(joints.size()); }
  const Vec3& at(int frame, int k) const {
    return values[static_cast<std::size_t>(frame) * joints.size() + static_cast<std::size_t>(k)];
  }
};

enum class TrajectorySpace {
  world,    // the clip's own world frame
  heading,  // relative to the hips on the ground, facing +Z, +Y up (needs the bone map)
};

struct TrajectoryOptions {
  TrajectorySpace space = TrajectorySpace::world;
  // The clip's up direction (unit); used by heading space only. Default: +Y.
  Vec3 up = Vec3::UnitY();
};

// The heading frame of one pose: origin at the hips projected on the ground plane through the
// world origin, +Z the facing direction (horizontal, from the hip joints' left-right axis),
// +Y `up`. Transform maps heading coordinates to world coordinates.
Transform heading_frame(const std::vector<Transform>& world, const BoneMap& bones, const Vec3& up);

// Positions of `joints` at every frame. Heading space needs `bones` (hips and upper legs).
JointTrajectories joint_positions(const Clip& clip, std::span<const int> joints,
                                  const TrajectoryOptions& options = {},
                                  const BoneMap* bones = nullptr);

// Time derivative by central differences (one-sided at the ends), in units per second. A single
// frame has zero velocity.
JointTrajectories joint_velocities(const JointTrajectories& positions);

struct MotionStrengthOptions {
  // Space the speeds are measured in. World: whole-body travel counts; heading: only motion
  // relative to the body (gesturing while walking weighs like gesturing in place).
  TrajectorySpace space = TrajectorySpace::world;
  Vec3 up = Vec3::UnitY();  // for heading space
  // Divide speeds by the skeleton's leg length so clips of different sizes and units compare
  // (leg lengths per second). Default off: the clip's units per second.
  bool per_leg_length = false;
};

// Per frame, the sum of the speeds of the salient joints (salient_bones(): head, hands, lower
// arms, lower legs, feet). Throws orate::Error when a salient bone is unmapped.
std::vector<double> motion_strength(const Clip& clip, const BoneMap& bones,
                                    const MotionStrengthOptions& options = {});

// Mean over both legs of |upper leg - lower leg| + |lower leg - foot| in the rest pose (bone
// lengths do not depend on the pose). Throws orate::Error when a leg bone is unmapped.
double leg_length(const Skeleton& skeleton, const BoneMap& bones);

}  // namespace orate::motion
