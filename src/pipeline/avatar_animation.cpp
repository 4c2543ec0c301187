// A performance on an avatar; see avatar_animation.hpp.
#include "orate/pipeline/avatar_animation.hpp"

#include <algorithm>

#include "orate/avatar/face_mapping.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/bone_map.hpp"
#include "orate/motion/retarget.hpp"

namespace orate::pipeline {
namespace {

std::size_t u(int i) { return static_cast<std::size_t>(i); }

void add_face(const face::FaceTrack& track, const avatar::Avatar& avatar,
              avatar::AvatarAnimation& out) {
  const avatar::FaceMapping mapping = avatar::face_mapping(avatar);
  std::array<float, face::kBlendShapeCount> arkit{};
  for (std::size_t m = 0; m < avatar.meshes.size(); ++m) {
    const avatar::Mesh& mesh = avatar.meshes[m];
    const int targets = static_cast<int>(mesh.target_names.size());
    if (targets == 0 || mesh.node < 0) continue;
    // Which drive moves each target of this mesh (-1: none, the default weight stays).
    std::vector<int> drive_of(u(targets), -1);
    for (std::size_t d = 0; d < mapping.targets.size(); ++d)
      for (const avatar::MorphTargetRef& ref : mapping.targets[d].refs)
        if (ref.mesh == static_cast<int>(m) && ref.target >= 0 && ref.target < targets)
          drive_of[u(ref.target)] = static_cast<int>(d);
    avatar::WeightTrack weights;
    weights.node = mesh.node;
    weights.targets = targets;
    weights.weights.reserve(u(out.frames) * u(targets));
    for (int f = 0; f < out.frames; ++f) {
      const int source = std::min(f, track.frame_count - 1);
      for (int c = 0; c < face::kBlendShapeCount; ++c)
        arkit[u(c)] = track.weights[u(source) * face::kBlendShapeCount + u(c)];
      for (int t = 0; t < targets; ++t)
        weights.weights.push_back(drive_of[u(t)] >= 0
                                      ? mapping.targets[u(drive_of[u(t)])].evaluate(arkit)
                                      : (u(t) < mesh.default_weights.size() ? mesh.default_weights[u(t)] : 0.0f));
    }
    out.weights.push_back(std::move(weights));
  }
}

void add_body(const motion::Clip& body, const avatar::Avatar& avatar, avatar::AvatarAnimation& out) {
  const avatar::AvatarSkeleton rig = avatar::avatar_skeleton(avatar);
  motion::RetargetOptions options;
  options.target_reference = rig.rest;
  const motion::Clip on_avatar =
      motion::retarget(body, motion::map_bones(body.skeleton, "the body motion"), rig.skeleton,
                       rig.bones, options);
  if (on_avatar.frames.empty()) return;
  const int hips = rig.bones.require(motion::Bone::hips);
  for (int j = 0; j < rig.skeleton.size(); ++j) {
    if (!rig.bones.bone_of(j)) continue;
    avatar::NodeTrack track;
    track.node = rig.node_of_joint[u(j)];
    // Node translations live in the parent's (possibly scaled) space.
    const float parent_scale = rig.parent_scale[u(j)];
    for (int f = 0; f < out.frames; ++f) {
      const motion::Pose& pose = on_avatar.frames[u(std::min(f, on_avatar.frame_count() - 1))];
      track.rotations.push_back(pose.rotations[u(j)].cast<float>().normalized());
      if (j == hips) track.translations.push_back(pose.translations[u(j)].cast<float>() / parent_scale);
    }
    out.nodes.push_back(std::move(track));
  }
}

}  // namespace

avatar::AvatarAnimation avatar_animation(const Performance& performance,
                                         const avatar::Avatar& avatar) {
  avatar::AvatarAnimation out;
  out.fps = performance.face.fps;
  out.frames = std::max(1, performance.face.frame_count);
  if (performance.face.frame_count > 0) add_face(performance.face, avatar, out);
  if (performance.body) add_body(performance.body->clip, avatar, out);
  if (out.weights.empty() && out.nodes.empty())
    fail("{}: nothing of the performance to put on this avatar (it has no morph targets{})",
         avatar.source, performance.body ? "" : " and there is no body motion: --motion-db");
  return out;
}

}  // namespace orate::pipeline
