// An avatar posed: node transforms and morph weights for one frame of an animation, and every
// mesh's vertices deformed by them (morph targets, then linear blend skinning), in world space.
// The renderer draws these; rest_bounds() is the same at the rest pose.
//
//   orate::avatar::AvatarFrame frame = orate::avatar::frame_of(avatar, animation, 42);
//   std::vector<orate::avatar::PosedMesh> meshes;
//   orate::avatar::pose_meshes(avatar, frame, meshes);     // reuses the buffers frame to frame
//   meshes[m].positions[p][v];                            // mesh m, primitive p, vertex v
//
// Deformation (glTF 2.0 "Skins" and "Morph Targets"): position = base + sum of weight * delta
// over the targets; a skinned primitive's vertex then goes through sum_i w_i * (world of joint i
// * inverse bind matrix i) (the mesh node's own transform does not apply), a rigid one through
// its node's world transform. Normals get the same morphs and the linear part of the same blend,
// renormalised.
#pragma once

#include <vector>

#include "orate/avatar/animation_export.hpp"
#include "orate/avatar/avatar.hpp"

namespace orate::avatar {

// World transforms of `nodes` (parents may come after children).
std::vector<Eigen::Affine3f> world_transforms(const std::vector<Node>& nodes);

struct AvatarFrame {
  std::vector<Node> nodes;                  // the avatar's nodes with the frame's TRS
  std::vector<Eigen::Affine3f> world;       // their world transforms
  std::vector<std::vector<float>> weights;  // per Avatar::meshes entry: one per morph target
};

// The avatar at rest: rest TRS, default morph weights.
AvatarFrame rest_frame(const Avatar& avatar);
// Frame `frame` (clamped to the animation's frames) of `animation` on the avatar: tracks
// override their node's rotation / translation and their mesh node's morph weights; the rest
// stays at rest. Throws orate::Error for a track naming a node the avatar lacks.
AvatarFrame frame_of(const Avatar& avatar, const AvatarAnimation& animation, int frame);

struct PosedPrimitive {
  std::vector<Vec3> positions;  // world space, one per vertex
  std::vector<Vec3> normals;    // unit, one per vertex; empty when the primitive has none
};
struct PosedMesh {
  std::vector<PosedPrimitive> primitives;  // as Mesh::primitives
};

// Deforms every mesh of the avatar for `frame` into `out` (resized to avatar.meshes; existing
// buffers are reused).
void pose_meshes(const Avatar& avatar, const AvatarFrame& frame, std::vector<PosedMesh>& out);

// How far the skin of the forearms and wrists stretches in a pose (issue 18: the built-in
// avatar's cuffs broke into spikes when the forearm twisted): over every triangle with a vertex
// bound (weight 0.1 or more) to a lower arm, a hand or a joint between them (a twist joint),
// and none bound mostly (0.5 or more) to a finger, the largest ratio of an edge's length posed to
// its length at rest. 1 when the avatar has no such triangle.
struct SkinStretch {
  float ratio = 1.0f;
  int mesh = -1, primitive = -1, triangle = -1;  // where, when some triangle counts
};
SkinStretch arm_skin_stretch(const Avatar& avatar, const std::vector<PosedMesh>& rest,
                             const std::vector<PosedMesh>& posed);

}  // namespace orate::avatar
