// Builders shared by the motion tests: hand-made humanoid skeletons and synthetic motion.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>
#include <random>
#include <string>

#include "orate/motion/bone_map.hpp"
#include "orate/motion/clip.hpp"
#include "orate/motion/skeleton.hpp"

namespace orate::motion::test {

// A Mixamo / Ready Player Me style skeleton (names as in brunette-t.glb) in a T-pose: metres,
// Y-up, facing +Z, the character's left on +X. 65 joints with fingers.
inline Skeleton make_mixamo_skeleton(const std::string& prefix = "") {
  Skeleton s;
  auto add = [&](const std::string& name, int parent, Vec3 offset, bool root = false) {
    Joint joint;
    joint.name = prefix + name;
    joint.parent = parent;
    joint.offset = offset;
    if (root) joint.channels = default_root_channels();
    return s.add_joint(joint);
  };
  auto end_site = [&](int joint, Vec3 offset) { s.set_end_site(joint, offset); };
  const int hips = add("Hips", -1, {0, 0.95, 0}, true);
  const int spine = add("Spine", hips, {0, 0.10, 0.0});
  const int spine1 = add("Spine1", spine, {0, 0.12, 0});
  const int spine2 = add("Spine2", spine1, {0, 0.14, 0});
  const int neck = add("Neck", spine2, {0, 0.15, 0});
  const int head = add("Head", neck, {0, 0.10, 0});
  end_site(add("HeadTop_End", head, {0, 0.18, 0}), {0, 0, 0});
  for (const std::string side : {"Left", "Right"}) {
    const double x = side == "Left" ? 1.0 : -1.0;
    const int shoulder = add(side + "Shoulder", spine2, {x * 0.06, 0.10, 0});
    const int arm = add(side + "Arm", shoulder, {x * 0.12, 0, 0});
    const int forearm = add(side + "ForeArm", arm, {x * 0.27, 0, 0});
    const int hand = add(side + "Hand", forearm, {x * 0.25, 0, 0});
    const std::array<std::pair<const char*, Vec3>, 5> fingers = {
        std::pair{"Thumb", Vec3{x * 0.03, -0.01, 0.03}}, {"Index", {x * 0.09, 0, 0.03}},
        {"Middle", {x * 0.09, 0, 0}}, {"Ring", {x * 0.09, 0, -0.01}},
        {"Pinky", {x * 0.08, 0, -0.03}}};
    for (const auto& [finger, base] : fingers) {
      int joint = add(side + "Hand" + finger + "1", hand, base);
      for (int k = 2; k <= 4; ++k)
        joint = add(side + "Hand" + finger + std::to_string(k), joint, {x * 0.03, 0, 0});
      end_site(joint, {0, 0, 0});
    }
    const int up_leg = add(side + "UpLeg", hips, {x * 0.09, -0.05, 0});
    const int leg = add(side + "Leg", up_leg, {0, -0.42, 0});
    const int foot = add(side + "Foot", leg, {0, -0.42, 0});
    const int toe = add(side + "ToeBase", foot, {0, -0.06, 0.12});
    end_site(add(side + "Toe_End", toe, {0, 0, 0.05}), {0, 0, 0});
  }
  return s;
}

// A Bandai-Namco-like skeleton: centimetres, 22 joints with 6 channels each, and every joint's
// local frame turned arbitrarily (as exporters with joint orients leave them), so its rest pose
// (all rotations zero) is a tangle rather than a standing pose. `standing_pose` makes it stand
// in a T-pose facing +Z with Y up.
struct BandaiLike {
  Skeleton skeleton;
  Pose standing_pose;
};

inline BandaiLike make_bandai_like_skeleton(unsigned seed = 3) {
  struct Spec {
    const char* name;
    const char* parent;
    Vec3 position;  // world position when standing
  };
  const std::vector<Spec> specs = {
      {"joint_Root", "", {0, 0, 0}},          {"Hips", "joint_Root", {0, 92, 0}},
      {"Spine", "Hips", {0, 107, 0}},         {"Chest", "Spine", {0, 116, 0}},
      {"Neck", "Chest", {0, 132, 0}},         {"Head", "Neck", {0, 139, 0}},
      {"Shoulder_L", "Chest", {5, 129, 0}},   {"UpperArm_L", "Shoulder_L", {18, 129, 0}},
      {"LowerArm_L", "UpperArm_L", {42, 129, 0}}, {"Hand_L", "LowerArm_L", {64, 129, 0}},
      {"Shoulder_R", "Chest", {-5, 129, 0}},  {"UpperArm_R", "Shoulder_R", {-18, 129, 0}},
      {"LowerArm_R", "UpperArm_R", {-42, 129, 0}}, {"Hand_R", "LowerArm_R", {-64, 129, 0}},
      {"UpperLeg_L", "Hips", {9, 86, 0}},     {"LowerLeg_L", "UpperLeg_L", {9, 47, 0}},
      {"Foot_L", "LowerLeg_L", {9, 7, 0}},    {"Toes_L", "Foot_L", {9, 1, 12}},
      {"UpperLeg_R", "Hips", {-9, 86, 0}},    {"LowerLeg_R", "UpperLeg_R", {-9, 47, 0}},
      {"Foot_R", "LowerLeg_R", {-9, 7, 0}},   {"Toes_R", "Foot_R", {-9, 1, 12}},
  };
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  BandaiLike out;
  std::vector<Quat> orientation;  // world orientation of each joint's frame when standing
  for (const Spec& spec : specs) {
    Joint joint;
    joint.name = spec.name;
    joint.channels = default_root_channels();
    joint.parent = spec.parent[0] ? out.skeleton.index_of(spec.parent) : -1;
    const Quat frame = joint.parent < 0 ? Quat::Identity()
                                        : Quat(unit(rng), unit(rng), unit(rng), unit(rng)).normalized();
    if (joint.parent >= 0) {
      const auto p = static_cast<std::size_t>(joint.parent);
      joint.offset = orientation[p].conjugate() * (spec.position - specs[p].position);
    } else {
      joint.offset = spec.position;
    }
    if (std::string(spec.name).rfind("Hand", 0) == 0 || std::string(spec.name).rfind("Toes", 0) == 0 ||
        std::string(spec.name) == "Head")
      joint.end_site = Vec3::Zero();
    out.skeleton.add_joint(joint);
    orientation.push_back(frame);
  }
  out.standing_pose = out.skeleton.rest_pose();
  for (int j = 0; j < out.skeleton.size(); ++j) {
    const int parent = out.skeleton.joint(j).parent;
    const auto ju = static_cast<std::size_t>(j);
    out.standing_pose.rotations[ju] =
        parent < 0 ? orientation[ju]
                   : Quat(orientation[static_cast<std::size_t>(parent)].conjugate() * orientation[ju]);
  }
  return out;
}

// Smooth pseudo-random motion: every joint turns by up to `degrees` about an axis of its own
// with a frequency of its own, the root sways and walks forward.
inline Clip make_wavy_clip(const Skeleton& skeleton, const Pose& base, int frames, double fps,
                           double degrees, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> frequency(0.2, 1.5);
  const int n = skeleton.size();
  std::vector<Vec3> axes;
  std::vector<double> rates, phases;
  for (int j = 0; j < n; ++j) {
    axes.push_back(Vec3(unit(rng), unit(rng), unit(rng)).normalized());
    rates.push_back(frequency(rng));
    phases.push_back(unit(rng) * 3.0);
  }
  Clip clip;
  clip.skeleton = skeleton;
  clip.frame_rate = fps;
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps;
    Pose pose = base;
    for (int j = 0; j < n; ++j) {
      const auto ju = static_cast<std::size_t>(j);
      const double angle = degrees * (std::numbers::pi / 180.0) *
                           std::sin(2.0 * std::numbers::pi * rates[ju] * t + phases[ju]);
      pose.rotations[ju] = (pose.rotations[ju] * Quat(Eigen::AngleAxisd(angle, axes[ju]))).normalized();
    }
    pose.translations[0] += Vec3(0.05 * std::sin(t), 0.02 * std::sin(3 * t), 0.1 * t) *
                            base.translations[0].norm();
    clip.frames.push_back(pose);
  }
  return clip;
}

// Angle in degrees between two directions.
inline double angle_degrees(const Vec3& a, const Vec3& b) {
  const double c = std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0);
  return std::acos(c) * 180.0 / std::numbers::pi;
}

// Bone segments whose directions a retargeted clip must keep: shoulders and limbs, and (where the
// two skeletons' neck chains agree) the neck.
struct BonePair {
  Bone from;
  Bone to;
};
inline const std::vector<BonePair> kLimbBones = {
    {Bone::left_shoulder, Bone::left_upper_arm},   {Bone::left_upper_arm, Bone::left_lower_arm},
    {Bone::left_lower_arm, Bone::left_hand},       {Bone::right_shoulder, Bone::right_upper_arm},
    {Bone::right_upper_arm, Bone::right_lower_arm}, {Bone::right_lower_arm, Bone::right_hand},
    {Bone::left_upper_leg, Bone::left_lower_leg},  {Bone::left_lower_leg, Bone::left_foot},
    {Bone::right_upper_leg, Bone::right_lower_leg}, {Bone::right_lower_leg, Bone::right_foot}};
inline const std::vector<BonePair> kNeckBones = {{Bone::neck, Bone::head}};

inline Vec3 bone_direction(const std::vector<Transform>& world, const BoneMap& bones,
                           BonePair pair) {
  return world[static_cast<std::size_t>(bones.require(pair.to))].position -
         world[static_cast<std::size_t>(bones.require(pair.from))].position;
}

// Worst angle over all frames between a target bone and the source bone turned into the target's
// axes.
inline double worst_direction_error(const Clip& source, const BoneMap& source_bones,
                                    const Clip& target, const BoneMap& target_bones,
                                    const Mat3& basis,
                                    const std::vector<BonePair>& pairs = kLimbBones) {
  double worst = 0.0;
  for (int f = 0; f < source.frame_count(); ++f) {
    const auto a = forward_kinematics(source.skeleton, source.frames[f]);
    const auto b = forward_kinematics(target.skeleton, target.frames[f]);
    for (const BonePair& pair : pairs) {
      if (!source_bones.has(pair.from) || !target_bones.has(pair.from)) continue;
      worst = std::max(worst, angle_degrees(basis * bone_direction(a, source_bones, pair),
                                            bone_direction(b, target_bones, pair)));
    }
  }
  return worst;
}


}  // namespace orate::motion::test
