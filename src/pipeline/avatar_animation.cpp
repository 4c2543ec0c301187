// A performance on an avatar; see avatar_animation.hpp.
#include "orate/pipeline/avatar_animation.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "orate/avatar/face_mapping.hpp"
#include "orate/core/error.hpp"
#include "orate/face/eyes.hpp"
#include "orate/motion/bone_map.hpp"
#include "orate/motion/quaternion.hpp"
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

// The share of a hand's twist about the forearm (pronation and supination) that the forearm
// takes when the avatar has no twist joints.
constexpr double kForearmTwistShare = 0.5;

bool is_twist_joint(const std::string& name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return lower.find("twist") != std::string::npos;
}

// Spreads each hand's twist about its forearm's axis up the forearm (issue 18: all of it at the
// wrist, linear blend skinning pinched the sleeve and the wrist into spikes). With twist joints
// under the lower arm (Ready Player Me / VRM / Character Creator / Unreal `*ForeArmTwist*`,
// `*LowerArmTwist*`, `lowerarm_twist_01_l`, siblings of the hand), each turns by the twist times
// its place along the forearm and the forearm and hand keep theirs; without, the forearm turns
// by kForearmTwistShare of it about its own axis (the wrist stays where it is) and the hand by
// the rest, so the hand's world orientation is unchanged either way. Returns the twist joints
// it moved.
std::vector<int> share_forearm_twist(motion::Clip& clip, const avatar::AvatarSkeleton& rig) {
  std::vector<int> moved;
  for (const auto& [lower, hand] : {std::pair{motion::Bone::left_lower_arm, motion::Bone::left_hand},
                                    std::pair{motion::Bone::right_lower_arm, motion::Bone::right_hand}}) {
    const auto f = rig.bones.find(lower), h = rig.bones.find(hand);
    if (!f || !h || rig.skeleton.joint(*h).parent != *f) continue;
    const motion::Vec3 along = rig.rest.translations[u(*h)];
    if (along.norm() < 1e-9) continue;
    const motion::Vec3 axis = along.normalized();
    struct Twist {
      int joint;
      double share;
    };
    std::vector<Twist> twists;
    for (const int c : rig.skeleton.children(*f))
      if (c != *h && !rig.bones.bone_of(c) && is_twist_joint(rig.skeleton.joint(c).name))
        twists.push_back({c, std::clamp(rig.rest.translations[u(c)].dot(axis) / along.norm(), 0.0, 1.0)});
    const motion::Quat rest_hand = rig.rest.rotations[u(*h)];
    for (motion::Pose& pose : clip.frames) {
      // The hand's turn from rest in the forearm's frame, and its twist about the forearm.
      const motion::Quat turn = pose.rotations[u(*h)] * rest_hand.conjugate();
      const motion::Quat twist = motion::swing_twist(turn, axis).twist;
      double angle = 2.0 * std::atan2(twist.vec().dot(axis), twist.w());
      if (angle > std::numbers::pi) angle -= 2.0 * std::numbers::pi;
      if (angle < -std::numbers::pi) angle += 2.0 * std::numbers::pi;
      if (twists.empty()) {
        const motion::Quat share(Eigen::AngleAxisd(kForearmTwistShare * angle, axis));
        pose.rotations[u(*f)] = (pose.rotations[u(*f)] * share).normalized();
        pose.rotations[u(*h)] = (share.conjugate() * pose.rotations[u(*h)]).normalized();
      } else {
        for (const Twist& t : twists)
          pose.rotations[u(t.joint)] =
              (motion::Quat(Eigen::AngleAxisd(t.share * angle, axis)) * pose.rotations[u(t.joint)]).normalized();
      }
    }
    for (const Twist& t : twists) moved.push_back(t.joint);
  }
  return moved;
}

void add_body(const motion::Clip& body, const motion::BoneMap& bones, const avatar::Avatar& avatar,
              avatar::AvatarAnimation& out) {
  const avatar::AvatarSkeleton rig = avatar::avatar_skeleton(avatar);
  motion::RetargetOptions options;
  options.target_reference = rig.rest;
  motion::Clip on_avatar = motion::retarget(body, bones, rig.skeleton, rig.bones, options);
  if (on_avatar.frames.empty()) return;
  const std::vector<int> twists = share_forearm_twist(on_avatar, rig);
  const int hips = rig.bones.require(motion::Bone::hips);
  for (int j = 0; j < rig.skeleton.size(); ++j) {
    if (!rig.bones.bone_of(j) && std::find(twists.begin(), twists.end(), j) == twists.end()) continue;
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

avatar::AvatarAnimation body_animation(const motion::Clip& body, const motion::BoneMap& bones,
                                       const avatar::Avatar& avatar) {
  avatar::AvatarAnimation out;
  out.fps = body.frame_rate;
  out.frames = std::max(1, body.frame_count());
  add_body(body, bones, avatar, out);
  return out;
}

}  // namespace orate::pipeline
