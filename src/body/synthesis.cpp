#include "orate/body/synthesis.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "orate/core/error.hpp"
#include "orate/motion/analysis.hpp"
#include "orate/motion/clip.hpp"
#include "orate/motion/quaternion.hpp"

namespace orate::body {
namespace {

using motion::Pose;
using motion::Quat;
using motion::Transform;
using motion::Vec3;

constexpr double kMaxFrameRate = 1000.0;
constexpr double kMaxBlendSeconds = 2.0;
constexpr double kMaxContactHeight = 1.0;
constexpr double kMaxContactSpeed = 10.0;
// Slot boundaries are frame times up to rounding: a boundary this close to a frame owns it.
constexpr double kFrameTimeEpsilon = 1e-9;

std::size_t u(int i) { return static_cast<std::size_t>(i); }

void check_options(const SynthesisOptions& o) {
  if (!std::isfinite(o.frame_rate) || o.frame_rate < 0.0 || o.frame_rate > kMaxFrameRate)
    fail("synthesis: frame_rate {} is outside (0, {}] (0: the database's)", o.frame_rate,
         kMaxFrameRate);
  if (!std::isfinite(o.blend_seconds) || o.blend_seconds < 0.0 || o.blend_seconds > kMaxBlendSeconds)
    fail("synthesis: blend_seconds {} is outside [0, {}]", o.blend_seconds, kMaxBlendSeconds);
  if (!std::isfinite(o.contact_height) || o.contact_height < 0.0 ||
      o.contact_height > kMaxContactHeight)
    fail("synthesis: contact_height {} is outside [0, {}] leg lengths", o.contact_height,
         kMaxContactHeight);
  if (!std::isfinite(o.contact_speed) || o.contact_speed < 0.0 || o.contact_speed > kMaxContactSpeed)
    fail("synthesis: contact_speed {} is outside [0, {}] leg lengths per second", o.contact_speed,
         kMaxContactSpeed);
}

void check_plan(const MotionDatabase& db, const RetrievalPlan& plan) {
  if (plan.nodes.empty()) fail("synthesis: the retrieval plan has no nodes");
  if (db.frames.empty() || db.nodes.empty()) fail("synthesis: the motion database has no frames");
  if (!std::isfinite(plan.duration_seconds) || plan.duration_seconds <= 0.0)
    fail("synthesis: plan duration {} s is not positive", plan.duration_seconds);
  for (std::size_t i = 0; i < plan.nodes.size(); ++i) {
    const PlannedNode& p = plan.nodes[i];
    if (p.node < 0 || p.node >= static_cast<int>(db.nodes.size()))
      fail("synthesis: plan slot {} names node {}, the database has {}", i, p.node, db.nodes.size());
    if (!std::isfinite(p.warp) || p.warp <= 0.0)
      fail("synthesis: plan slot {} has warp {}, not positive", i, p.warp);
    if (!std::isfinite(p.start_seconds) || !std::isfinite(p.end_seconds) ||
        p.end_seconds < p.start_seconds)
      fail("synthesis: plan slot {} spans [{}, {}) s, not a time range", i, p.start_seconds,
           p.end_seconds);
  }
}

// Rotation about `up` and translation on the ground plane applied to every root joint.
void apply_root_transform(const motion::Skeleton& skeleton, const Transform& t, Pose& pose) {
  for (int j = 0; j < skeleton.size(); ++j) {
    if (skeleton.joint(j).parent != -1) continue;
    pose.translations[u(j)] = t.rotation * pose.translations[u(j)] + t.position;
    pose.rotations[u(j)] = (t.rotation * pose.rotations[u(j)]).normalized();
  }
}

// The pose one frame after `last`, continuing the step from `before` to `last`.
Pose extrapolate(const Pose& before, const Pose& last) {
  Pose next = last;
  for (std::size_t j = 0; j < last.rotations.size(); ++j) {
    const Quat step = last.rotations[j] * motion::same_hemisphere(before.rotations[j],
                                                                  last.rotations[j]).inverse();
    next.rotations[j] = (step * last.rotations[j]).normalized();
    next.translations[j] = 2.0 * last.translations[j] - before.translations[j];
  }
  return next;
}

// 1 at k = 0, falling smoothly to 0 at k = window.
double decay(int k, int window) {
  if (window <= 0 || k >= window) return 0.0;
  const double x = static_cast<double>(k) / window;
  return 1.0 - x * x * (3.0 - 2.0 * x);
}

struct Offset {
  std::vector<Quat> rotations;
  std::vector<Vec3> translations;
};

Offset offset_between(const Pose& target, const Pose& source) {
  Offset d;
  d.rotations.resize(target.rotations.size());
  d.translations.resize(target.translations.size());
  for (std::size_t j = 0; j < target.rotations.size(); ++j) {
    d.rotations[j] =
        (target.rotations[j] *
         motion::same_hemisphere(source.rotations[j], target.rotations[j]).inverse()).normalized();
    d.translations[j] = target.translations[j] - source.translations[j];
  }
  return d;
}

void add_offset(const Offset& d, double weight, Pose& pose) {
  if (weight <= 0.0) return;
  for (std::size_t j = 0; j < pose.rotations.size(); ++j) {
    pose.rotations[j] =
        (motion::slerp_shortest(Quat::Identity(), d.rotations[j], weight) * pose.rotations[j])
            .normalized();
    pose.translations[j] += weight * d.translations[j];
  }
}

Vec3 horizontal(const Vec3& v, const Vec3& up) { return v - v.dot(up) * up; }

void lock_feet(const MotionDatabase& db, const SynthesisOptions& options, motion::Clip& clip) {
  const int count = clip.frame_count();
  if (count < 2) return;
  const Vec3 up = db.up.normalized();
  const int feet[2] = {db.bones.require(motion::Bone::left_foot),
                       db.bones.require(motion::Bone::right_foot)};
  std::vector<Vec3> position(u(count) * 2);
  std::vector<Transform> world;
  double floor = INFINITY;
  for (int f = 0; f < count; ++f) {
    motion::forward_kinematics(clip.skeleton, clip.frames[u(f)], world);
    for (int k = 0; k < 2; ++k) {
      position[u(f) * 2 + u(k)] = world[u(feet[k])].position;
      floor = std::min(floor, world[u(feet[k])].position.dot(up));
    }
  }
  const double height = options.contact_height * db.leg_length;
  const double speed = options.contact_speed * db.leg_length;
  // Positions are measured before the correction: the correction is a horizontal translation of
  // the whole body, so it moves a foot by exactly the accumulated offset.
  Vec3 correction = Vec3::Zero();
  for (int f = 1; f < count; ++f) {
    Vec3 drift = Vec3::Zero();
    int contacts = 0;
    for (int k = 0; k < 2; ++k) {
      const Vec3& now = position[u(f) * 2 + u(k)];
      const Vec3& before = position[u(f - 1) * 2 + u(k)];
      const bool low = now.dot(up) - floor <= height && before.dot(up) - floor <= height;
      const bool slow = (now - before).norm() * clip.frame_rate <= speed;
      if (low && slow) {
        drift += horizontal(now - before, up);
        ++contacts;
      }
    }
    if (contacts > 0) correction -= drift / contacts;
    for (int j = 0; j < clip.skeleton.size(); ++j)
      if (clip.skeleton.joint(j).parent == -1) clip.frames[u(f)].translations[u(j)] += correction;
  }
}

}  // namespace

motion::Clip synthesize_motion(const MotionDatabase& db, const RetrievalPlan& plan,
                               const SynthesisOptions& options) {
  check_options(options);
  check_plan(db, plan);
  const double fps = options.frame_rate > 0.0 ? options.frame_rate : db.frame_rate;
  const int total = std::max(1, static_cast<int>(std::lround(plan.duration_seconds * fps)));
  const int window = static_cast<int>(std::lround(options.blend_seconds * fps));

  motion::Clip out;
  out.skeleton = db.skeleton;
  out.frame_rate = fps;
  out.frames.reserve(u(total));
  std::vector<Transform> world;

  const std::size_t slots = plan.nodes.size();
  for (std::size_t i = 0; i < slots && out.frame_count() < total; ++i) {
    const PlannedNode& p = plan.nodes[i];
    const int first = out.frame_count();
    const int end =
        i + 1 == slots
            ? total
            : std::clamp(static_cast<int>(std::ceil(plan.nodes[i + 1].start_seconds * fps -
                                                    kFrameTimeEpsilon)),
                         first, total);
    if (end <= first) continue;  // a slot shorter than one output frame

    const motion::Clip source = node_clip(db, p.node);
    const int played = std::clamp(p.node_frames > 0 ? p.node_frames : source.frame_count(), 1,
                                  source.frame_count());
    const double last_time = (played - 1) / db.frame_rate;
    std::vector<Pose> poses;
    poses.reserve(u(end - first));
    for (int f = first; f < end; ++f) {
      const double t = std::clamp((f / fps - p.start_seconds) / p.warp, 0.0, last_time);
      poses.push_back(motion::sample(source, t));
    }

    if (first > 0) {
      // Root alignment: the node's first heading frame onto the previous output frame's.
      const Pose& last = out.frames.back();
      motion::forward_kinematics(db.skeleton, last, world);
      const Transform target = motion::heading_frame(world, db.bones, db.up);
      motion::forward_kinematics(db.skeleton, poses.front(), world);
      const Transform from = motion::heading_frame(world, db.bones, db.up);
      Transform align;
      align.rotation = (target.rotation * from.rotation.inverse()).normalized();
      align.position = target.position - align.rotation * from.position;
      for (Pose& pose : poses) apply_root_transform(db.skeleton, align, pose);

      // Offset blend towards the previous motion continued one frame.
      const Pose& before = out.frame_count() >= 2 ? out.frames[out.frames.size() - 2] : last;
      const Offset d = offset_between(extrapolate(before, last), poses.front());
      for (int k = 0; k < static_cast<int>(poses.size()) && k < window; ++k)
        add_offset(d, decay(k, window), poses[u(k)]);
    }
    for (Pose& pose : poses) out.frames.push_back(std::move(pose));
  }
  // A plan whose slots end before its duration: hold the last pose.
  while (out.frame_count() < total) out.frames.push_back(out.frames.back());

  if (options.foot_locking) lock_feet(db, options, out);
  return out;
}

}  // namespace orate::body
