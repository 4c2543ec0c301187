// Analytic two-bone inverse kinematics (upper leg -> lower leg -> foot, upper arm -> forearm ->
// hand) on a pose.
//
//   using namespace orate::motion;
//   BoneMap bones = map_bones(skeleton);
//   TwoBoneChain leg{bones.require(Bone::left_upper_leg), bones.require(Bone::left_lower_leg),
//                    bones.require(Bone::left_foot)};
//   std::vector<Transform> world = forward_kinematics(skeleton, pose);
//   Vec3 reached = solve_two_bone_ik(skeleton, world, leg, target, facing, pose);
//
// Method: the chain is first bent in its own plane (the plane through its three joints) until the
// end joint lies at the target's distance from the root joint (law of cosines), then the whole
// chain is turned about the root joint onto the target so that the middle joint stays in the
// plane spanned by the root-to-target line and the chain's original bend direction (the pole).
// Bone lengths never change; the end joint keeps its world orientation (its children follow it).
#pragma once

#include <vector>

#include "orate/motion/skeleton.hpp"

namespace orate::motion {

// Joint indices of a chain: `lower`'s parent must be `upper` and `end`'s parent `lower`.
struct TwoBoneChain {
  int upper = -1;
  int lower = -1;
  int end = -1;
};

struct TwoBoneIkOptions {
  // Longest root-to-end distance the solve asks for, as a fraction of the two bones' total
  // length (a chain already straighter than that may keep its own extension); (0, 1].
  // Default 0.999: a fully straight chain has an undefined bend plane and a knee angle that
  // changes infinitely fast with reach.
  double max_reach = 0.999;
};

// Turns chain.upper and chain.lower (and counter-rotates chain.end) in `pose` so that the end
// joint reaches `target` (world), or the point nearest it on the reachable sphere when it is out
// of reach, and returns the end joint's new world position. `world` is forward_kinematics of
// `pose` before the solve (only the chain and chain.upper's parent are read; chains that share no
// joints can be solved one after another with the same `world`). `pole_hint` (world; need not be
// unit) is the bend direction used when the chain is too straight to define its own. A chain
// folded onto its root joint is left unchanged. Throws orate::Error when the chain's joints are not
// parent and child of one another, a bone has zero length, the sizes do not fit the skeleton, or
// max_reach is outside (0, 1].
Vec3 solve_two_bone_ik(const Skeleton& skeleton, const std::vector<Transform>& world,
                       const TwoBoneChain& chain, const Vec3& target, const Vec3& pole_hint,
                       Pose& pose, const TwoBoneIkOptions& options = {});

}  // namespace orate::motion
