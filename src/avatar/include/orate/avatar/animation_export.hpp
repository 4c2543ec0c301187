// Animation onto an avatar and out as GLB: the avatar's node hierarchy as a motion::Skeleton (so
// body motion can be retargeted onto it), and the avatar file written back with one animation of
// node TRS and morph-target weight channels (docs/avatar.md, "Animated GLB export").
//
//   orate::avatar::Avatar avatar = orate::avatar::load_avatar("brunette-t.glb");
//   orate::avatar::AvatarSkeleton rig = orate::avatar::avatar_skeleton(avatar);
//   orate::motion::Clip on_avatar = orate::motion::retarget(body, body_bones, rig.skeleton,
//                                                           rig.bones, {.target_reference = rig.rest});
//   orate::avatar::AvatarAnimation animation{30.0, frames};
//   animation.nodes.push_back({node, rotations, translations});   // per animated node
//   animation.weights.push_back({mesh_node, target_count, weights});
//   orate::avatar::write_animated_glb(avatar, animation, "speech.glb");
//
// The export copies the avatar's GLB (or VRM) container as it is, every mesh, texture and
// extension untouched, appends the animation's keyframes to its binary chunk and adds the
// accessors, buffer views and one animation (LINEAR samplers, one per channel) to its JSON; a node
// stored as a matrix is rewritten as the translation, rotation and scale it decomposes into
// (glTF animates TRS nodes only).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "orate/avatar/avatar.hpp"
#include "orate/motion/skeleton.hpp"

namespace orate::avatar {

// The avatar's nodes that make up its skeleton (the skins' joints, the humanoid bones and their
// ancestors), ordered parents first, as a skeleton whose rest pose is the nodes' rest TRS.
struct AvatarSkeleton {
  motion::Skeleton skeleton;
  motion::BoneMap bones;      // the avatar's humanoid bones, as joints of `skeleton`
  motion::Pose rest;          // the nodes' rest rotations and translations (scale is not kept)
  std::vector<int> node_of_joint;  // avatar node index of each joint
  // Per joint: the uniform scale of its node's ancestors, which its translation is multiplied by
  // in `skeleton` (divide by it to get back the node's own translation).
  std::vector<float> parent_scale;
};

// Throws orate::Error naming the avatar when it has no humanoid bones to animate.
AvatarSkeleton avatar_skeleton(const Avatar& avatar);

// Keyframes of one node: one rotation and/or one translation per frame (either may be empty).
struct NodeTrack {
  int node = -1;
  std::vector<Quat> rotations;
  std::vector<Vec3> translations;
};

// Morph-target weights of one mesh node: frames x targets values, frame-major, in the mesh's
// target order.
struct WeightTrack {
  int node = -1;
  int targets = 0;
  std::vector<float> weights;
};

struct AvatarAnimation {
  double fps = 30.0;  // (0, 1000]
  int frames = 0;     // >= 1; every track has this many frames
  std::string name = "orate";
  std::vector<NodeTrack> nodes;
  std::vector<WeightTrack> weights;
};

// Writes the avatar's file (avatar.source, a .glb or .vrm) with `animation` added to `output`
// (atomically: nothing is left behind on failure). Throws orate::Error for an avatar file that is
// not a self-contained binary glTF (a .gltf with external buffers), a track naming a node the
// file lacks, a weight track for a node without that many morph targets, a track of the wrong
// length or with non-finite values, or an unwritable output.
void write_animated_glb(const Avatar& avatar, const AvatarAnimation& animation,
                        const std::filesystem::path& output);

}  // namespace orate::avatar
