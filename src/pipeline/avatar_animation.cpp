// A performance on an avatar; see avatar_animation.hpp.
#include "orate/pipeline/avatar_animation.hpp"

#include <algorithm>
#include <utility>
#include <vector>

#include "orate/avatar/face_mapping.hpp"
#include "orate/core/error.hpp"
#include "orate/face/eyes.hpp"
#include "orate/motion/bone_map.hpp"
#include "orate/motion/retarget.hpp"

namespace orate::pipeline {
namespace {

std::size_t u(int i) { return static_cast<std::size_t>(i); }

// The gaze channels of one eye by the way they turn it (face/fusion.cpp's eye rotations).
struct Gaze {
  face::BlendShape right, left, down, up;  // towards the subject's right, left; down, up
};
constexpr Gaze kLeftGaze{face::BlendShape::eyeLookInLeft, face::BlendShape::eyeLookOutLeft,
                         face::BlendShape::eyeLookDownLeft, face::BlendShape::eyeLookUpLeft};
constexpr Gaze kRightGaze{face::BlendShape::eyeLookOutRight, face::BlendShape::eyeLookInRight,
                          face::BlendShape::eyeLookDownRight, face::BlendShape::eyeLookUpRight};

bool is_gaze(face::BlendShape channel) {
  for (const Gaze& g : {kLeftGaze, kRightGaze})
    if (channel == g.right || channel == g.left || channel == g.down || channel == g.up)
      return true;
  return false;
}

bool is_eye(const avatar::Avatar& avatar, int node) {
  return node >= 0 && (node == avatar.humanoid.left_eye || node == avatar.humanoid.right_eye);
}

// Whether a gaze-driven morph target would turn an eye that its bone already turns (add_eyes):
// Ready Player Me's eyeLook* targets on the EyeLeft/EyeRight meshes, skinned to the eye bones,
// rotate the eyeballs by about 22 degrees at weight 1. The same targets on the head mesh (the lids
// following the gaze) move no vertex of an eye bone and stay driven.
bool turns_an_eye(const avatar::Avatar& avatar, const avatar::Mesh& mesh, int target,
                  const avatar::TargetDrive& drive) {
  if (mesh.skin < 0 ||
      std::none_of(drive.terms.begin(), drive.terms.end(),
                   [](const avatar::ArkitTerm& term) { return is_gaze(term.channel); }))
    return false;
  const std::vector<int>& joints = avatar.skins[u(mesh.skin)].joints;
  for (const avatar::Primitive& primitive : mesh.primitives) {
    if (primitive.joints.empty() || u(target) >= primitive.targets.size()) continue;
    const std::vector<avatar::Vec3>& deltas = primitive.targets[u(target)].position_deltas;
    for (std::size_t v = 0; v < deltas.size(); ++v) {
      if (deltas[v].isZero()) continue;
      for (int k = 0; k < 4; ++k)
        if (primitive.weights[v][k] > 0.0f && is_eye(avatar, joints[primitive.joints[v][u(k)]]))
          return true;
    }
  }
  return false;
}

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
        if (ref.mesh == static_cast<int>(m) && ref.target >= 0 && ref.target < targets &&
            !turns_an_eye(avatar, mesh, ref.target, mapping.targets[d]))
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

// The eye bones turned by the gaze channels, as face/fusion.cpp turns them into Live Link's eye
// rotations: yaw > 0 towards the subject's right, pitch > 0 down, relative to the head (the eye's
// parent). The turn is built in avatar space at rest (glTF avatars face +Z with +Y up, the
// subject's right is -X): yaw about the vertical, then pitch about the left-right axis it carries
// along, so the gaze's azimuth is the yaw and its elevation the pitch. Conjugated by the eye's rest
// world rotation it becomes a turn in the eye's own frame after its rest rotation, so the eye
// turns within the head wherever the body puts the head.
void add_eyes(const face::FaceTrack& track, const avatar::Avatar& avatar,
              avatar::AvatarAnimation& out) {
  const std::vector<Eigen::Affine3f> rest = avatar.rest_world_transforms();
  for (const auto& [node, gaze] : {std::pair{avatar.humanoid.left_eye, kLeftGaze},
                                   std::pair{avatar.humanoid.right_eye, kRightGaze}}) {
    if (node < 0) continue;
    const avatar::Quat rest_world(rest[u(node)].rotation());
    avatar::NodeTrack eye;
    eye.node = node;
    for (int f = 0; f < out.frames; ++f) {
      const int source = std::min(f, track.frame_count - 1);
      const auto yaw = static_cast<float>(
          face::kEyeYawRadians * (track.at(source, gaze.right) - track.at(source, gaze.left)));
      const auto pitch = static_cast<float>(
          face::kEyePitchRadians * (track.at(source, gaze.down) - track.at(source, gaze.up)));
      // About +Y a positive angle turns +Z towards +X, the subject's left; about +X, towards -Y.
      const avatar::Quat turn = Eigen::AngleAxisf(-yaw, avatar::Vec3::UnitY()) *
                                Eigen::AngleAxisf(pitch, avatar::Vec3::UnitX());
      const avatar::Quat& rest_local = avatar.nodes[u(node)].rotation;
      eye.rotations.push_back(
          (rest_local * rest_world.conjugate() * turn * rest_world).normalized());
    }
    out.nodes.push_back(std::move(eye));
  }
}

void add_body(const motion::Clip& body, const motion::BoneMap& bones, const avatar::Avatar& avatar,
              avatar::AvatarAnimation& out) {
  const avatar::AvatarSkeleton rig = avatar::avatar_skeleton(avatar);
  motion::RetargetOptions options;
  options.target_reference = rig.rest;
  const motion::Clip on_avatar =
      motion::retarget(body, bones, rig.skeleton, rig.bones, options);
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
  if (performance.face.frame_count > 0) {
    add_face(performance.face, avatar, out);
    add_eyes(performance.face, avatar, out);
  }
  if (performance.body) add_body(performance.body->clip, body_bones(*performance.body), avatar, out);
  if (out.weights.empty() && out.nodes.empty())
    fail("{}: nothing of the performance to put on this avatar (it has no morph targets or eye "
         "bones{})",
         avatar.source, performance.body ? "" : " and there is no body motion: --motion-db");
  return out;
}

}  // namespace orate::pipeline
