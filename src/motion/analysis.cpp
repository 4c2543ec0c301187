#include "orate/motion/analysis.hpp"

#include <cmath>

#include "orate/core/error.hpp"

namespace orate::motion {

namespace {

const Vec3& position_of(const std::vector<Transform>& world, int joint) {
  return world[static_cast<std::size_t>(joint)].position;
}

}  // namespace

Transform heading_frame(const std::vector<Transform>& world, const BoneMap& bones, const Vec3& up) {
  const Vec3 hips = position_of(world, bones.require(Bone::hips));
  Vec3 left = position_of(world, bones.require(Bone::left_upper_leg)) -
              position_of(world, bones.require(Bone::right_upper_leg));
  left -= up * left.dot(up);
  if (left.norm() < 1e-9) {
    // Hip joints stacked vertically (a lying pose): fall back to the hips' own rotation.
    left = world[static_cast<std::size_t>(bones.require(Bone::hips))].rotation * Vec3::UnitX();
    left -= up * left.dot(up);
  }
  left.normalize();
  const Vec3 forward = left.cross(up).normalized();
  Mat3 axes;
  axes.col(0) = up.cross(forward);
  axes.col(1) = up;
  axes.col(2) = forward;
  Transform frame;
  frame.rotation = Quat(axes).normalized();
  frame.position = hips - up * hips.dot(up);
  return frame;
}

JointTrajectories joint_positions(const Clip& clip, std::span<const int> joints,
                                  const TrajectoryOptions& options, const BoneMap* bones) {
  for (int joint : joints) {
    if (joint < 0 || joint >= clip.skeleton.size())
      fail("joint_positions: joint index {} is outside the skeleton's {} joints", joint,
           clip.skeleton.size());
  }
  const bool heading = options.space == TrajectorySpace::heading;
  if (heading && !bones) fail("joint_positions: heading space needs the bone map");
  const Vec3 up = options.up.normalized();
  JointTrajectories out;
  out.frame_rate = clip.frame_rate;
  out.frame_count = clip.frame_count();
  out.joints.assign(joints.begin(), joints.end());
  out.values.reserve(clip.frames.size() * joints.size());
  std::vector<Transform> world;
  for (const Pose& pose : clip.frames) {
    forward_kinematics(clip.skeleton, pose, world);
    if (heading) {
      const Transform frame = heading_frame(world, *bones, up);
      const Quat inverse = frame.rotation.conjugate();
      for (int joint : joints) out.values.push_back(inverse * (position_of(world, joint) - frame.position));
    } else {
      for (int joint : joints) out.values.push_back(position_of(world, joint));
    }
  }
  return out;
}

JointTrajectories joint_velocities(const JointTrajectories& positions) {
  JointTrajectories out = positions;
  const int frames = positions.frame_count;
  const int joints = positions.joint_count();
  const double rate = positions.frame_rate;
  for (int f = 0; f < frames; ++f) {
    const int before = f > 0 ? f - 1 : f;
    const int after = f + 1 < frames ? f + 1 : f;
    const double span = static_cast<double>(after - before);
    for (int k = 0; k < joints; ++k) {
      out.values[static_cast<std::size_t>(f * joints + k)] =
          span > 0.0 ? Vec3((positions.at(after, k) - positions.at(before, k)) * (rate / span))
                     : Vec3(Vec3::Zero());
    }
  }
  return out;
}

std::vector<double> motion_strength(const Clip& clip, const BoneMap& bones,
                                    const MotionStrengthOptions& options) {
  std::vector<int> joints;
  for (Bone bone : salient_bones()) joints.push_back(bones.require(bone));
  const JointTrajectories velocity =
      joint_velocities(joint_positions(clip, joints, {options.space, options.up}, &bones));
  const double scale = options.per_leg_length ? 1.0 / leg_length(clip.skeleton, bones) : 1.0;
  std::vector<double> strength(static_cast<std::size_t>(velocity.frame_count), 0.0);
  for (int f = 0; f < velocity.frame_count; ++f) {
    double sum = 0.0;
    for (int k = 0; k < velocity.joint_count(); ++k) sum += velocity.at(f, k).norm();
    strength[static_cast<std::size_t>(f)] = sum * scale;
  }
  return strength;
}

double leg_length(const Skeleton& skeleton, const BoneMap& bones) {
  const std::vector<Transform> rest = forward_kinematics(skeleton, skeleton.rest_pose());
  double total = 0.0;
  for (auto [upper, lower, foot] : {std::tuple{Bone::left_upper_leg, Bone::left_lower_leg,
                                               Bone::left_foot},
                                    std::tuple{Bone::right_upper_leg, Bone::right_lower_leg,
                                               Bone::right_foot}}) {
    const Vec3& hip = position_of(rest, bones.require(upper));
    const Vec3& knee = position_of(rest, bones.require(lower));
    const Vec3& ankle = position_of(rest, bones.require(foot));
    total += (knee - hip).norm() + (ankle - knee).norm();
  }
  const double length = total / 2.0;
  if (!(length > 0.0)) fail("leg_length: the skeleton's legs have zero length");
  return length;
}

}  // namespace orate::motion
