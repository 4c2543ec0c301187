#include "orate/body/synthesis.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "orate/core/error.hpp"
#include "orate/core/numeric.hpp"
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
  check_option("synthesis", "pause_calm_seconds", o.pause_calm_seconds, 0.0, 5.0);
  check_option("synthesis", "pause_ramp_seconds", o.pause_ramp_seconds, 0.0, 2.0);
  check_option("synthesis", "max_arm_turn_degrees", o.max_arm_turn_degrees, 0.0, 180.0);
  check_option("synthesis", "max_arm_turn_change_degrees", o.max_arm_turn_change_degrees, 0.0, 180.0);
  check_option("synthesis", "rest_hold_seconds", o.rest_hold_seconds, 0.0, 2.0);
  check_option("synthesis", "rest_blend_seconds", o.rest_blend_seconds, 0.0, 2.0);
  check_option("synthesis", "loudness_gain", o.loudness_gain, 0.0, 2.0);
}

void check_plan(const MotionDatabase& db, const RetrievalPlan& plan) {
  if (plan.nodes.empty()) fail("synthesis: the retrieval plan has no nodes");
  if (db.frames.empty() || db.nodes.empty()) fail("synthesis: the motion database has no frames");
  if (!std::isfinite(plan.duration_seconds) || plan.duration_seconds <= 0.0)
    fail("synthesis: plan duration {} s is not positive", plan.duration_seconds);
  for (std::size_t i = 0; i < plan.pauses.size(); ++i) {
    const Pause& p = plan.pauses[i];
    if (!std::isfinite(p.start_seconds) || !std::isfinite(p.end_seconds) ||
        p.end_seconds < p.start_seconds)
      fail("synthesis: plan pause {} spans [{}, {}) s, not a time range", i, p.start_seconds,
           p.end_seconds);
  }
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

// An inertialization: where the output must go on from the motion that played so far (its last
// pose and per-frame step) and become a new motion (whose first two poses are given), the
// difference per joint (rotation as quaternion log, translation) and the difference of their
// steps, so that the offset added to the new motion starts at the difference with the step
// difference as its rate and decays to zero by the quintic whose value, rate and acceleration
// vanish at the window's end: pose, velocity and acceleration stay continuous. The rate's part
// along the difference is bounded (kMaxClosingRate, kMaxOpeningRate), so the blend does not
// swing far past either motion.
struct Inertialization {
  std::vector<Vec3> rotation, rotation_step, translation, translation_step;
};

// With rate r (per window) along the offset x, x * fall(s) + r * rate(s) stays above 0 for
// r >= -kMaxClosingRate * x (the least of fall(s) / rate(s) over the window is 2.5), and below
// 1.5 x for r <= kMaxOpeningRate * x: the blend never swings past the new motion, and past the
// old one by at most half the offset (unbounded, the swing bent knees backwards at joins of
// straight-legged steps).
constexpr double kMaxClosingRate = 2.5;
constexpr double kMaxOpeningRate = 3.0;

Vec3 closing_step(const Vec3& offset, const Vec3& step, int window) {
  const double size = offset.norm();
  if (size <= 0.0 || window <= 0) return Vec3::Zero();
  const Vec3 direction = offset / size;
  const double along = step.dot(direction);
  const double bounded =
      std::clamp(along, -kMaxClosingRate * size / window, kMaxOpeningRate * size / window);
  return step + (bounded - along) * direction;
}

Inertialization inertialize(const Pose& before, const Pose& last, const Pose& first,
                            const Pose& second, int window) {
  const Pose continued = extrapolate(before, last);
  Inertialization d;
  const std::size_t joints = last.rotations.size();
  d.rotation.resize(joints);
  d.rotation_step.resize(joints);
  d.translation.resize(joints);
  d.translation_step.resize(joints);
  for (std::size_t j = 0; j < joints; ++j) {
    const Quat offset = continued.rotations[j] *
                        motion::same_hemisphere(first.rotations[j], continued.rotations[j]).inverse();
    d.rotation[j] = motion::quat_log(motion::same_hemisphere(offset, Quat::Identity()));
    const Quat old_step =
        last.rotations[j] * motion::same_hemisphere(before.rotations[j], last.rotations[j]).inverse();
    const Quat new_step =
        second.rotations[j] * motion::same_hemisphere(first.rotations[j], second.rotations[j]).inverse();
    d.rotation_step[j] = closing_step(
        d.rotation[j],
        motion::quat_log(motion::same_hemisphere(old_step, Quat::Identity())) -
            motion::quat_log(motion::same_hemisphere(new_step, Quat::Identity())),
        window);
    d.translation[j] = continued.translations[j] - first.translations[j];
    d.translation_step[j] = closing_step(d.translation[j],
                                         (last.translations[j] - before.translations[j]) -
                                             (second.translations[j] - first.translations[j]),
                                         window);
  }
  return d;
}

// The offset of frame k (from 0) of a window of `window` frames added to `pose`.
void apply_inertialization(const Inertialization& d, int k, int window, Pose& pose) {
  if (k >= window) return;
  const double s = static_cast<double>(k) / window;
  const double s3 = s * s * s;
  const double value = 1.0 - s3 * (10.0 - 15.0 * s + 6.0 * s * s);  // the smootherstep's fall
  const double rate = (s - s3 * (6.0 - 8.0 * s + 3.0 * s * s)) * window;
  for (std::size_t j = 0; j < pose.rotations.size(); ++j) {
    pose.rotations[j] =
        (motion::quat_exp(value * d.rotation[j] + rate * d.rotation_step[j]) * pose.rotations[j])
            .normalized();
    pose.translations[j] += value * d.translation[j] + rate * d.translation_step[j];
  }
}

Vec3 horizontal(const Vec3& v, const Vec3& up) { return v - v.dot(up) * up; }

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

// Calm in pauses: inside each pause, each joint's local rotation and translation follow the
// motion through a first-order low pass whose rate per frame eases from 1 (the motion itself)
// down to 1 - exp(-1 / (pause_calm_seconds * fps)) over the ramp after the pause starts: a
// slower, lagging copy. Where the pause ends, the motion resumes by inertialization over the
// ramp, as at a join.
void calm_in_pauses(const RetrievalPlan& plan, const SynthesisOptions& options, motion::Clip& clip) {
  const int count = clip.frame_count();
  if (options.pause_calm_seconds <= 0.0 || count < 2) return;
  const double fps = clip.frame_rate;
  const double calm_rate = 1.0 - std::exp(-1.0 / (options.pause_calm_seconds * fps));
  const int ramp_frames = static_cast<int>(std::lround(options.pause_ramp_seconds * fps));
  for (const Pause& pause : plan.pauses) {
    const int first = std::clamp(
        static_cast<int>(std::ceil(pause.start_seconds * fps - kFrameTimeEpsilon)), 1, count);
    const int end = std::clamp(
        static_cast<int>(std::ceil(pause.end_seconds * fps - kFrameTimeEpsilon)), first, count);
    if (end <= first) continue;
    motion::Pose state = clip.frames[u(first - 1)];
    for (int f = first; f < end; ++f) {
      const double rate = 1.0 - ramp(f - first + 1, ramp_frames) * (1.0 - calm_rate);
      motion::Pose& pose = clip.frames[u(f)];
      for (std::size_t j = 0; j < pose.rotations.size(); ++j) {
        state.rotations[j] = motion::slerp_shortest(state.rotations[j], pose.rotations[j], rate);
        state.translations[j] += rate * (pose.translations[j] - state.translations[j]);
      }
      pose = state;
    }
    if (end >= count) continue;
    // Resume: inertialization from the calmed motion back into the retrieved one.
    const Inertialization lag =
        inertialize(clip.frames[u(end - 2)], clip.frames[u(end - 1)], clip.frames[u(end)],
                    clip.frames[u(std::min(end + 1, count - 1))], ramp_frames);
    const int stop = std::min(count, end + ramp_frames);
    for (int f = end; f < stop; ++f) apply_inertialization(lag, f - end, ramp_frames, clip.frames[u(f)]);
  }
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
    floor = std::min(floor, percentile(std::move(heights), 100.0 * kFloorQuantile));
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

// The turn about the up axis and move on the ground taking `pose`'s heading frame onto
// `target`'s (for apply_root_transform).
Transform heading_alignment(const MotionDatabase& db, const Pose& pose, const Pose& target,
                            std::vector<Transform>& world) {
  motion::forward_kinematics(db.skeleton, target, world);
  const Transform wanted = motion::heading_frame(world, db.bones, db.up);
  motion::forward_kinematics(db.skeleton, pose, world);
  const Transform own = motion::heading_frame(world, db.bones, db.up);
  Transform align;
  align.rotation = (wanted.rotation * own.rotation.inverse()).normalized();
  align.position = wanted.position - align.rotation * own.position;
  return align;
}

// `pose` turned and moved on the ground so that its heading frame is `target`'s.
Pose on_heading_of(const MotionDatabase& db, Pose pose, const Pose& target,
                   std::vector<Transform>& world) {
  apply_root_transform(db.skeleton, heading_alignment(db, pose, target, world), pose);
  return pose;
}

// Start at rest: the idle pose held, then inertialized into the motion over rest_blend_seconds.
void start_at_rest(const MotionDatabase& db, const Pose& idle, const SynthesisOptions& options,
                   motion::Clip& clip) {
  const int n = clip.frame_count();
  const int hold = std::min(n, static_cast<int>(std::lround(options.rest_hold_seconds * clip.frame_rate)));
  const int window = static_cast<int>(std::lround(options.rest_blend_seconds * clip.frame_rate));
  std::vector<Transform> world;
  const Pose rest = on_heading_of(db, idle, clip.frames.front(), world);
  for (int f = 0; f < hold; ++f) clip.frames[u(f)] = rest;
  if (hold >= n) return;
  const Pose& first = clip.frames[u(hold)];
  const Inertialization d =
      inertialize(rest, rest, first, hold + 1 < n ? clip.frames[u(hold + 1)] : first, window);
  for (int k = 0; k < window && hold + k < n; ++k)
    apply_inertialization(d, k, window, clip.frames[u(hold + k)]);
}

// End at rest: every joint eased into the idle pose (on the heading frame where the return
// starts, so the body stays where it stands and then holds still even if the motion was
// turning), then held.
void end_at_rest(const MotionDatabase& db, const Pose& idle, const SynthesisOptions& options,
                 motion::Clip& clip) {
  const int n = clip.frame_count();
  const int hold = static_cast<int>(std::lround(options.rest_hold_seconds * clip.frame_rate));
  const int blend = static_cast<int>(std::lround(options.rest_blend_seconds * clip.frame_rate));
  const int first = std::max(0, n - hold - blend);
  std::vector<Transform> world;
  const Pose rest = on_heading_of(db, idle, clip.frames[u(first)], world);
  for (int f = first; f < n; ++f) {
    Pose& pose = clip.frames[u(f)];
    const double w = ramp(f - first + 1, std::max(1, blend));
    for (std::size_t j = 0; j < pose.rotations.size(); ++j) {
      pose.rotations[j] = motion::slerp_shortest(pose.rotations[j], rest.rotations[j], w);
      pose.translations[j] += w * (rest.translations[j] - pose.translations[j]);
    }
  }
}

// The arm turning limits (SynthesisOptions::max_arm_turn_degrees): per side, from the shoulder
// to the hand, each joint's orientation relative to the hips is tracked by a limiter whose
// angular velocity (a rotation vector per frame) moves towards the step that would reach the
// motion's orientation, by at most the change limit per frame, never faster than the speed limit,
// and, while catching up, no faster than it could stop within the remaining angle. Each joint's
// local rotation is then taken relative to its limited parent, so the children ride on it.
void limit_arm_turning(const MotionDatabase& db, const SynthesisOptions& options,
                       const SynthesisContinuation* from, motion::Clip& clip) {
  constexpr double kReferenceFps = 30.0, kRadians = 3.14159265358979323846 / 180.0;
  const double speed_limit = options.max_arm_turn_degrees * kRadians * kReferenceFps / clip.frame_rate;
  const double change_limit = options.max_arm_turn_change_degrees * kRadians *
                              (kReferenceFps / clip.frame_rate) * (kReferenceFps / clip.frame_rate);
  if (speed_limit <= 0.0 || change_limit <= 0.0 || clip.frames.empty()) return;
  const motion::BoneMap& bones = db.bones;
  const auto hips = bones.find(motion::Bone::hips);
  if (!hips) return;
  using motion::Bone;
  std::vector<int> chain;  // both arms, each parent before its child
  for (const auto& side : {std::array{Bone::left_shoulder, Bone::left_upper_arm, Bone::left_lower_arm, Bone::left_hand},
                           std::array{Bone::right_shoulder, Bone::right_upper_arm, Bone::right_lower_arm, Bone::right_hand}})
    for (Bone bone : side)
      if (auto joint = bones.find(bone)) chain.push_back(*joint);
  if (chain.empty()) return;
  const motion::Skeleton& skeleton = clip.skeleton;
  const std::size_t joints = u(skeleton.size());
  // The joints between the hips and the chain (spine, shoulders, arms), parents first (a
  // skeleton lists every parent before its children): their orientations relative to the hips
  // are products of local rotations, no full forward kinematics needed.
  std::vector<char> needed(joints, 0);
  for (int j : chain)
    for (int k = j; k != *hips; k = skeleton.joint(k).parent) {
      if (k < 0) return;  // an arm not under the hips: nothing to measure it against
      needed[u(k)] = 1;
    }
  std::vector<int> path;
  for (int j = 0; j < skeleton.size(); ++j)
    if (needed[u(j)]) path.push_back(j);
  const auto relative = [&](const Pose& pose, std::vector<Quat>& out) {
    for (int j : path) {
      const int parent = skeleton.joint(j).parent;
      out[u(j)] = parent == *hips ? pose.rotations[u(j)]
                                  : (out[u(parent)] * pose.rotations[u(j)]).normalized();
    }
  };
  std::vector<Quat> state(joints, Quat::Identity());  // limited orientations (chain joints only)
  std::vector<Vec3> velocity(joints, Vec3::Zero());
  std::vector<Quat> wanted(joints, Quat::Identity()), limited(joints, Quat::Identity());
  int first = 0;
  if (from) {
    std::vector<Quat> before(joints, Quat::Identity());
    relative(from->before_last, before);
    relative(from->last, wanted);
    for (int j : chain) {
      state[u(j)] = wanted[u(j)];
      velocity[u(j)] = motion::angular_velocity(before[u(j)], wanted[u(j)], 1.0);
    }
  } else {
    relative(clip.frames.front(), wanted);
    for (int j : chain) state[u(j)] = wanted[u(j)];
    first = 1;
  }
  for (int f = first; f < clip.frame_count(); ++f) {
    Pose& pose = clip.frames[u(f)];
    relative(pose, wanted);
    limited = wanted;  // the parents of the chain's first joints stay as they are
    for (int j : chain) {
      const std::size_t k = u(j);
      Vec3 step = motion::angular_velocity(state[k], wanted[k], 1.0);
      const double remaining = step.norm();
      const double cap = std::min(speed_limit, std::sqrt(2.0 * change_limit * remaining));
      if (remaining > cap) step *= cap / remaining;
      Vec3 change = step - velocity[k];
      if (change.norm() > change_limit) change *= change_limit / change.norm();
      velocity[k] += change;
      state[k] = (motion::quat_exp(0.5 * velocity[k]) * state[k]).normalized();
      limited[k] = state[k];
      const int parent = skeleton.joint(j).parent;
      pose.rotations[k] = (limited[u(parent)].conjugate() * state[k]).normalized();
    }
  }
}

}  // namespace

// SynthesisOptions::loudness_gain: the gain's bound and the half width of its two box filters.
constexpr double kLoudnessGainBound = 0.5;
constexpr double kPi = 3.14159265358979323846;
constexpr double kLoudnessSmoothSeconds = 0.25;
// Envelope values above this share of its mean count as speaking (the gain's reference level).
constexpr double kSpeakingFraction = 0.2;

// Per output frame, the gain on the arms' turn away from the idle pose; empty when off.
std::vector<double> loudness_gains(const MotionDatabase& db, const RetrievalPlan& plan,
                                   const SynthesisOptions& options, double fps, int count) {
  if (options.loudness_gain <= 0.0 || plan.loudness.empty() || count < 1) return {};
  double mean = 0.0;
  for (const float e : plan.loudness) mean += e;
  mean /= static_cast<double>(plan.loudness.size());
  double speaking = 0.0;
  int loud = 0;
  for (const float e : plan.loudness)
    if (e > kSpeakingFraction * mean) {
      speaking += e;
      ++loud;
    }
  if (loud == 0 || !(speaking > 0.0)) return {};
  speaking /= loud;
  std::vector<double> gain(u(count), 1.0);
  for (int f = 0; f < count; ++f) {
    const auto at = static_cast<std::size_t>(std::clamp<long>(std::lround(f / fps * db.frame_rate), 0,
                                                               static_cast<long>(plan.loudness.size()) - 1));
    gain[u(f)] = std::clamp(1.0 + options.loudness_gain * (plan.loudness[at] / speaking - 1.0),
                            1.0 - kLoudnessGainBound, 1.0 + kLoudnessGainBound);
  }
  // Semantic gestures are never made smaller than authored, so they still read (docs/gestures.md);
  // in loud speech they grow like the beats.
  for (const PlannedNode& p : plan.nodes) {
    if (!db.nodes.at(u(p.node)).kind) continue;
    const int first = std::clamp(static_cast<int>(std::floor(p.start_seconds * fps)), 0, count);
    const int end = std::clamp(static_cast<int>(std::ceil(p.end_seconds * fps)), first, count);
    for (int f = first; f < end; ++f) gain[u(f)] = std::max(1.0, gain[u(f)]);
  }
  const int half = std::max(1, static_cast<int>(std::lround(kLoudnessSmoothSeconds * fps)));
  gain = moving_average<double>(gain, half);
  return moving_average<double>(gain, half);
}

// Each arm joint's turn away from the idle pose, times `gain`.
void scale_arms(const MotionDatabase& db, const Pose& idle, double gain, Pose& pose) {
  for (const motion::Bone bone :
       {motion::Bone::left_shoulder, motion::Bone::left_upper_arm, motion::Bone::left_lower_arm,
        motion::Bone::left_hand, motion::Bone::right_shoulder, motion::Bone::right_upper_arm,
        motion::Bone::right_lower_arm, motion::Bone::right_hand}) {
    const auto joint = db.bones.find(bone);
    if (!joint) continue;
    motion::Quat& q = pose.rotations[u(*joint)];
    const motion::Quat& rest = idle.rotations[u(*joint)];
    const Eigen::AngleAxisd away(motion::Quat(rest.conjugate() * q).normalized());
    double angle = away.angle();
    if (angle > kPi) angle -= 2.0 * kPi;
    q = (rest * motion::Quat(Eigen::AngleAxisd(angle * gain, away.axis()))).normalized();
  }
}

motion::Clip synthesize_motion(const MotionDatabase& db, const RetrievalPlan& plan,
                               const SynthesisOptions& options,
                               const SynthesisContinuation* from) {
  check_options(options);
  check_plan(db, plan);
  if (from) {
    motion::check_pose(db.skeleton, from->last, "synthesis: continuation's last pose");
    motion::check_pose(db.skeleton, from->before_last,
                       "synthesis: continuation's before_last pose");
  }
  const double fps = options.frame_rate > 0.0 ? options.frame_rate : db.frame_rate;
  const int total = std::max(1, static_cast<int>(std::lround(plan.duration_seconds * fps)));
  const int window = static_cast<int>(std::lround(options.blend_seconds * fps));

  // The beats' gain with the loudness, applied to each node's poses before the joins blend them
  // (so a continuation's first frames run on from the previous clip's, gain and all).
  const std::vector<double> gains = loudness_gains(db, plan, options, fps, total);
  const Pose idle = (options.start_at_rest && !from) || options.end_at_rest || !gains.empty()
                        ? idle_pose(db)
                        : Pose{};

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
      if (!gains.empty()) scale_arms(db, idle, gains[u(f)], poses.back());
    }

    if (first > 0 || from) {
      // Root alignment: the node's first heading frame onto the previous output frame's (the
      // continued clip's last for the first node of a continuation).
      const Pose& last = first > 0 ? out.frames.back() : from->last;
      const Transform align = heading_alignment(db, poses.front(), last, world);
      for (Pose& pose : poses) apply_root_transform(db.skeleton, align, pose);

      // Inertialization from the previous motion into this node's.
      const Pose& before = first >= 2 ? out.frames[u(first - 2)]
                           : first == 1 ? (from ? from->last : last)
                                        : from->before_last;
      const Inertialization d =
          inertialize(before, last, poses.front(), poses.size() >= 2 ? poses[1] : poses.front(),
                      window);
      for (int k = 0; k < static_cast<int>(poses.size()) && k < window; ++k)
        apply_inertialization(d, k, window, poses[u(k)]);
    }
    for (Pose& pose : poses) out.frames.push_back(std::move(pose));
  }
  // A plan whose slots end before its duration: hold the last pose.
  while (out.frame_count() < total) out.frames.push_back(out.frames.back());

  if (options.start_at_rest && !from) start_at_rest(db, idle, options, out);
  calm_in_pauses(plan, options, out);
  if (options.end_at_rest) end_at_rest(db, idle, options, out);
  if (options.foot_locking) lock_feet(db, options, out);
  limit_arm_turning(db, options, from, out);
  return out;
}

motion::Pose idle_pose(const MotionDatabase& db) {
  if (db.frames.empty()) fail("synthesis: the motion database has no frames");
  constexpr double kStillPercentile = 10.0;
  const double still = db.strength.size() == db.frames.size()
                           ? percentile({db.strength.begin(), db.strength.end()}, kStillPercentile)
                           : std::numeric_limits<double>::infinity();
  const int hips = db.bones.require(motion::Bone::hips);
  const int left = db.bones.require(motion::Bone::left_hand);
  const int right = db.bones.require(motion::Bone::right_hand);
  const Vec3 up = db.up.normalized();
  std::vector<Transform> world;
  std::size_t best = 0;
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < db.frames.size(); ++i) {
    if (db.strength.size() == db.frames.size() && db.strength[i] > still) continue;
    motion::forward_kinematics(db.skeleton, db.frames[i], world);
    const double height = (world[u(left)].position + world[u(right)].position -
                           2.0 * world[u(hips)].position).dot(up);
    if (height < lowest) {
      lowest = height;
      best = i;
    }
  }
  return db.frames[best];
}

}  // namespace orate::body
