#include "orate/body/synthesis.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "orate/core/error.hpp"
#include "orate/motion/analysis.hpp"
#include "orate/motion/clip.hpp"
#include "orate/motion/ik.hpp"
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
constexpr double kMaxContactMinSeconds = 2.0;
constexpr double kMaxLockBlendSeconds = 1.0;
// A foot in contact stays in contact until its height or speed exceeds this many times the
// entry thresholds (hysteresis: no flicker at the threshold).
constexpr double kContactRelease = 1.5;
// The floor: the lower of the two feet's 5th-percentile heights (as the skating evaluation).
constexpr double kFloorQuantile = 0.05;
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
  if (!std::isfinite(o.contact_min_seconds) || o.contact_min_seconds < 0.0 ||
      o.contact_min_seconds > kMaxContactMinSeconds)
    fail("synthesis: contact_min_seconds {} is outside [0, {}]", o.contact_min_seconds,
         kMaxContactMinSeconds);
  if (!std::isfinite(o.lock_blend_seconds) || o.lock_blend_seconds < 0.0 ||
      o.lock_blend_seconds > kMaxLockBlendSeconds)
    fail("synthesis: lock_blend_seconds {} is outside [0, {}]", o.lock_blend_seconds,
         kMaxLockBlendSeconds);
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

// 0 at k = 0, rising smoothly to 1 at k = frames (> 0) and after: the quintic smootherstep,
// whose first and second derivatives vanish at both ends, so a blend adds no acceleration step
// (no jerk spike) where it starts or ends.
double ramp(int k, int frames) {
  if (k >= frames) return 1.0;
  const double x = static_cast<double>(k) / frames;
  return x * x * x * (x * (6.0 * x - 15.0) + 10.0);
}

// 1 at k = 0, falling smoothly to 0 at k = window (0 throughout for an empty window).
double decay(int k, int window) { return window <= 0 ? 0.0 : 1.0 - ramp(k, window); }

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

// The q-quantile of values (nearest rank below).
double quantile(std::vector<double> values, double q) {
  const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[static_cast<std::size_t>(k)];
}

// Contact frames of one foot (at least two frames): entered on a frame where the foot and its
// previous frame lie within `height` of the floor and it moves slower than `speed`, held while it
// stays within kContactRelease times both; gaps and contacts shorter than `min_frames` are filled
// and dropped.
std::vector<char> detect_contacts(const std::vector<Vec3>& position, const Vec3& up, double floor,
                                  double height, double speed, double fps, int min_frames) {
  const int count = static_cast<int>(position.size());
  std::vector<char> contact(u(count), 0);
  bool in = false;
  for (int f = 1; f < count; ++f) {
    const double now = position[u(f)].dot(up) - floor;
    const double before = position[u(f - 1)].dot(up) - floor;
    const double v = (position[u(f)] - position[u(f - 1)]).norm() * fps;
    const double factor = in ? kContactRelease : 1.0;
    in = std::max(now, before) <= factor * height && v <= factor * speed;
    contact[u(f)] = in ? 1 : 0;
  }
  contact[0] = contact[1];  // a flag judges the step into its frame; the first has none
  // Runs of equal flags as [begin, end); a short gap between contacts is filled first, then a
  // short contact is dropped.
  for (const char flag : {char{0}, char{1}}) {
    for (int f = 0; f < count;) {
      int end = f;
      while (end < count && contact[u(end)] == contact[u(f)]) ++end;
      const bool inner = f > 0 && end < count;
      if (contact[u(f)] == flag && end - f < min_frames && (flag == 1 || inner))
        std::fill(contact.begin() + f, contact.begin() + end, static_cast<char>(1 - flag));
      f = end;
    }
  }
  return contact;
}

// Horizontal offset from the foot's own position to its locked position, per frame: in a contact
// phase the foot is held at its position at the phase start (plus what is left of an earlier
// release), eased in over `blend` frames; after the phase the offset eases out over `blend`
// frames.
std::vector<Vec3> lock_offsets(const std::vector<Vec3>& position, const std::vector<char>& contact,
                               const Vec3& up, int blend) {
  const int count = static_cast<int>(position.size());
  std::vector<Vec3> offset(u(count), Vec3::Zero());
  Vec3 target = Vec3::Zero(), released = Vec3::Zero();
  int phase_start = 0, release_start = 0;
  for (int f = 0; f < count; ++f) {
    if (!contact[u(f)] && f > 0 && contact[u(f - 1)]) {
      release_start = f;
      released = offset[u(f - 1)];
    }
    const Vec3 carried = released * decay(f - release_start + 1, blend);
    if (!contact[u(f)]) {
      offset[u(f)] = carried;
      continue;
    }
    if (f == 0 || !contact[u(f - 1)]) {
      phase_start = f;
      target = position[u(f)] + carried;
    }
    const Vec3 locked = horizontal(target - position[u(f)], up);
    offset[u(f)] = carried + ramp(f - phase_start, blend) * (locked - carried);
  }
  return offset;
}

void lock_feet(const MotionDatabase& db, const SynthesisOptions& options, motion::Clip& clip) {
  const int count = clip.frame_count();
  if (count < 2) return;
  const Vec3 up = db.up.normalized();
  const motion::TwoBoneChain legs[2] = {
      {db.bones.require(motion::Bone::left_upper_leg),
       db.bones.require(motion::Bone::left_lower_leg), db.bones.require(motion::Bone::left_foot)},
      {db.bones.require(motion::Bone::right_upper_leg),
       db.bones.require(motion::Bone::right_lower_leg),
       db.bones.require(motion::Bone::right_foot)}};
  std::vector<Vec3> position[2];
  std::vector<Transform> world;
  for (int f = 0; f < count; ++f) {
    motion::forward_kinematics(clip.skeleton, clip.frames[u(f)], world);
    for (int k = 0; k < 2; ++k) position[k].push_back(world[u(legs[k].end)].position);
  }
  // The floor as the evaluation sees it: robust to a few frames of a foot dipping below it.
  double floor = INFINITY;
  for (const std::vector<Vec3>& track : position) {
    std::vector<double> heights;
    heights.reserve(track.size());
    for (const Vec3& p : track) heights.push_back(p.dot(up));
    floor = std::min(floor, quantile(std::move(heights), kFloorQuantile));
  }
  const int min_frames =
      static_cast<int>(std::lround(options.contact_min_seconds * clip.frame_rate));
  std::vector<char> contact[2];
  for (int k = 0; k < 2; ++k)
    contact[k] =
        detect_contacts(position[k], up, floor, options.contact_height * db.leg_length,
                        options.contact_speed * db.leg_length, clip.frame_rate, min_frames);

  // Root: cancel the horizontal drift of the contact feet (their mean when both touch), so IK
  // has less to reach. A horizontal translation of the whole body moves each foot by exactly the
  // accumulated correction.
  std::vector<Vec3> correction(u(count), Vec3::Zero());
  for (int f = 1; f < count; ++f) {
    Vec3 drift = Vec3::Zero();
    int contacts = 0;
    for (int k = 0; k < 2; ++k) {
      if (!contact[k][u(f)] || !contact[k][u(f - 1)]) continue;
      drift += horizontal(position[k][u(f)] - position[k][u(f - 1)], up);
      ++contacts;
    }
    correction[u(f)] =
        correction[u(f - 1)] - (contacts > 0 ? Vec3(drift / contacts) : Vec3::Zero());
  }
  for (int f = 1; f < count; ++f) {
    for (int j = 0; j < clip.skeleton.size(); ++j)
      if (clip.skeleton.joint(j).parent == -1)
        clip.frames[u(f)].translations[u(j)] += correction[u(f)];
    for (int k = 0; k < 2; ++k) position[k][u(f)] += correction[u(f)];
  }
  if (!options.leg_ik) return;

  // Legs: each foot onto its locked position by two-bone IK, its world orientation kept.
  const int blend =
      std::max(1, static_cast<int>(std::lround(options.lock_blend_seconds * clip.frame_rate)));
  std::vector<Vec3> offset[2];
  for (int k = 0; k < 2; ++k) offset[k] = lock_offsets(position[k], contact[k], up, blend);
  for (int f = 0; f < count; ++f) {
    if (offset[0][u(f)].isZero() && offset[1][u(f)].isZero()) continue;
    motion::Pose& pose = clip.frames[u(f)];
    motion::forward_kinematics(clip.skeleton, pose, world);
    // Knees bend forward where a leg is too straight to say which way it bends.
    const Vec3 facing = motion::heading_frame(world, db.bones, up).rotation * Vec3::UnitZ();
    for (int k = 0; k < 2; ++k)
      if (!offset[k][u(f)].isZero())
        motion::solve_two_bone_ik(clip.skeleton, world, legs[k],
                                  position[k][u(f)] + offset[k][u(f)], facing, pose);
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
      const double t = std::clamp(node_time_at(db, p, f / fps), 0.0, last_time);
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
