#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "body_test_support.hpp"
#include "orate/body/evaluate.hpp"
#include "orate/body/retrieval.hpp"
#include "orate/body/synthesis.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/analysis.hpp"
#include "orate/motion/bone_map.hpp"
#include "orate/motion/bvh.hpp"
#include "test_data.hpp"

namespace orate::body {
namespace {

using ::testing::HasSubstr;
using motion::Quat;
using motion::Vec3;

// A join's root step may be this many times the largest per-frame root step inside the source
// clips (a warp of 0.8 alone makes steps 1.25 times longer).
constexpr double kRootJumpFactor = 2.0;
// A join's largest joint rotation step may be this many times the 99th percentile of the
// per-frame joint rotation steps inside the source clips.
constexpr double kRotationJumpFactor = 2.0;
// Same bound over the whole blend window after a join (the decaying offset adds to the motion).
constexpr double kBlendWindowFactor = 3.0;
constexpr double kPercentile = 0.99;
// Calm in pauses: the mean rotation step inside a pause is at most this share of the retrieved
// motion's.
constexpr double kCalmFraction = 0.5;
// With foot locking a contact foot's horizontal speed falls to (nearly) zero: at most this
// fraction of its speed without locking.
constexpr double kLockedSkatingFraction = 0.1;

// Skating (the `orate eval body` metric), in cm/s: the ZEGGS skeleton's legs are this long in
// centimetres, so a database's centimetre is its leg length / kZeggsLegLengthCm.
constexpr double kZeggsLegLengthCm = 78.1;
constexpr double kContactBandCm = 3.0;
constexpr double kFloorQuantile = 0.05;
// The acceptance bar for foot skating.
constexpr double kSkatingBarCmPerSecond = 2.0;
// A pinned foot: below this horizontal speed, database units per second.
constexpr double kPinnedSpeed = 1e-6;
// On the shuffling takes IK pins at least this much more of the contact frames than root
// locking alone.
constexpr double kIkPinnedGain = 0.25;
// IK may make the per-frame knee angle and hip-to-ankle distance steps at most this many times
// the largest of the motion without it (lock transitions add no pops).
constexpr double kIkStepFactor = 1.5;

std::size_t u(int i) { return static_cast<std::size_t>(i); }

Vec3 root_position(const motion::Pose& pose) { return pose.translations[0]; }

// World positions of the legs' joints (hip, knee, ankle) and the facing direction, per frame.
struct LegTracks {
  std::vector<Vec3> hip[2], knee[2], ankle[2], facing;
};

LegTracks leg_tracks(const MotionDatabase& db, const motion::Clip& clip) {
  using motion::Bone;
  const Bone bones[2][3] = {{Bone::left_upper_leg, Bone::left_lower_leg, Bone::left_foot},
                            {Bone::right_upper_leg, Bone::right_lower_leg, Bone::right_foot}};
  LegTracks t;
  std::vector<motion::Transform> world;
  for (const motion::Pose& pose : clip.frames) {
    motion::forward_kinematics(clip.skeleton, pose, world);
    for (int k = 0; k < 2; ++k) {
      t.hip[k].push_back(world[u(db.bones.require(bones[k][0]))].position);
      t.knee[k].push_back(world[u(db.bones.require(bones[k][1]))].position);
      t.ankle[k].push_back(world[u(db.bones.require(bones[k][2]))].position);
    }
    t.facing.push_back(motion::heading_frame(world, db.bones, db.up).rotation * Vec3::UnitZ());
  }
  return t;
}

// The skating metric of `orate eval body` (cm/s) and, through `pinned`, the fraction of its
// contact frames where the foot does not move at all.
double skating_cm_per_second(const MotionDatabase& db, const motion::Clip& clip,
                             double* pinned = nullptr) {
  const LegTracks t = leg_tracks(db, clip);
  const Vec3 up = db.up.normalized();
  const double cm = db.leg_length / kZeggsLegLengthCm;
  double floor = INFINITY;
  for (const auto& ankle : t.ankle) {
    std::vector<double> heights;
    for (const Vec3& p : ankle) heights.push_back(p.dot(up));
    std::sort(heights.begin(), heights.end());
    floor = std::min(floor, heights[static_cast<std::size_t>(
                                kFloorQuantile * static_cast<double>(heights.size() - 1))]);
  }
  double sum = 0.0;
  int frames = 0, still = 0;
  for (const auto& ankle : t.ankle)
    for (std::size_t f = 1; f < ankle.size(); ++f) {
      if (ankle[f].dot(up) - floor > kContactBandCm * cm ||
          ankle[f - 1].dot(up) - floor > kContactBandCm * cm)
        continue;
      Vec3 d = ankle[f] - ankle[f - 1];
      d -= d.dot(up) * up;
      const double speed = d.norm() * clip.frame_rate;
      sum += speed / cm;
      ++frames;
      if (speed < kPinnedSpeed) ++still;
    }
  if (pinned) *pinned = frames > 0 ? static_cast<double>(still) / frames : 0.0;
  return frames > 0 ? sum / frames : 0.0;
}

double knee_angle_degrees(const LegTracks& t, int k, std::size_t f) {
  return motion::angle_between_degrees(
      Quat::FromTwoVectors(t.hip[k][f] - t.knee[k][f], t.ankle[k][f] - t.knee[k][f]),
      Quat::Identity());
}

// The knee's offset from the hip-ankle line along the facing direction (> 0: bent forward).
double knee_bend(const LegTracks& t, int k, std::size_t f) {
  const Vec3 axis = (t.ankle[k][f] - t.hip[k][f]).normalized();
  const Vec3 knee = t.knee[k][f] - t.hip[k][f];
  return (knee - knee.dot(axis) * axis).dot(t.facing[f]);
}

// The gesture clip with shuffling legs (knees bent 20 degrees): every 2 s each foot slides
// 12 degrees of hip swing along the floor for 1.4 s, then lifts and swings back in 0.6 s, the
// right foot half a cycle after the left. Root locking cannot hold both feet: they slide apart.
motion::Clip make_shuffling_clip(double seconds, double beats_per_second, double phase) {
  using namespace orate::motion;
  Clip clip = test::make_gesture_clip(seconds, beats_per_second, phase);
  const BoneMap bones = map_bones(clip.skeleton);
  const Bone legs[2][3] = {{Bone::left_upper_leg, Bone::left_lower_leg, Bone::left_foot},
                           {Bone::right_upper_leg, Bone::right_lower_leg, Bone::right_foot}};
  constexpr double kCycle = 2.0, kSlide = 0.7, kBend = 20.0, kSwing = 6.0;
  for (int f = 0; f < clip.frame_count(); ++f) {
    for (int k = 0; k < 2; ++k) {
      const double s = std::fmod(f / clip.frame_rate / kCycle + 0.5 * k + phase, 1.0);
      double swing = 0.0, lift = 0.0;
      if (s < kSlide) {
        swing = -kSwing + 2.0 * kSwing * s / kSlide;
      } else {
        const double x = (s - kSlide) / (1.0 - kSlide);
        swing = kSwing - 2.0 * kSwing * x * x * (3.0 - 2.0 * x);
        lift = std::sin(std::numbers::pi * x);
      }
      // Thigh forward (negative about X), shin back, foot turned back flat.
      const double thigh = -kBend / 2 - swing - 30.0 * lift, shin = kBend + 60.0 * lift;
      Pose& pose = clip.frames[u(f)];
      pose.rotations[u(bones.require(legs[k][0]))] =
          quat_from_euler_degrees({0, thigh, 0}, EulerOrder{});
      pose.rotations[u(bones.require(legs[k][1]))] =
          quat_from_euler_degrees({0, shin, 0}, EulerOrder{});
      pose.rotations[u(bones.require(legs[k][2]))] =
          quat_from_euler_degrees({0, -thigh - shin, 0}, EulerOrder{});
    }
  }
  return clip;
}

MotionDatabase build_shuffling_database(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir / "takes");
  motion::write_bvh(dir / "takes" / "shuffle_a.bvh", make_shuffling_clip(8.0, 1.0, 0.0));
  motion::write_bvh(dir / "takes" / "shuffle_b.bvh", make_shuffling_clip(7.0, 1.3, 0.3));
  return build_motion_database(dir / "takes");
}

// Largest angle (degrees) between any joint's local rotations in two poses.
double max_rotation_step(const motion::Pose& a, const motion::Pose& b) {
  double worst = 0.0;
  for (std::size_t j = 0; j < a.rotations.size(); ++j)
    worst = std::max(worst, motion::angle_between_degrees(a.rotations[j], b.rotations[j]));
  return worst;
}

double percentile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  const auto index = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1));
  return values[index];
}

// Output frame index where each slot after the first starts (as synthesize_motion assigns them).
std::vector<int> join_frames(const RetrievalPlan& plan, double fps) {
  std::vector<int> joins;
  for (std::size_t i = 1; i < plan.nodes.size(); ++i)
    joins.push_back(static_cast<int>(std::ceil(plan.nodes[i].start_seconds * fps - 1e-9)));
  return joins;
}

class Synthesis : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    db_ = new MotionDatabase(test::build_tiny_database(orate::test::temp_dir("body_synthesis")));
    shuffling_db_ = new MotionDatabase(
        build_shuffling_database(orate::test::temp_dir("body_synthesis_shuffling")));
  }
  static void TearDownTestSuite() {
    delete db_;
    delete shuffling_db_;
  }
  static RetrievalPlan plan(double seconds, std::uint64_t seed = 0,
                            const MotionDatabase* db = nullptr) {
    const MotionDatabase& from = db ? *db : *db_;
    RetrievalInput input;
    input.duration_seconds = seconds;
    input.onset_envelope = test::pulse_envelope(seconds, from.frame_rate, 2.5);
    RetrievalOptions options;
    options.seed = seed;
    return retrieve_motion(from, input, options);
  }
  static MotionDatabase* db_;
  static MotionDatabase* shuffling_db_;  // feet sliding apart and stepping
};
MotionDatabase* Synthesis::db_ = nullptr;
MotionDatabase* Synthesis::shuffling_db_ = nullptr;

TEST_F(Synthesis, CoversThePlanOnTheDatabaseSkeleton) {
  for (const double seconds : {10.0, 23.47, 0.3}) {
    const RetrievalPlan p = plan(seconds);
    const motion::Clip clip = synthesize_motion(*db_, p);
    EXPECT_DOUBLE_EQ(clip.frame_rate, db_->frame_rate);
    EXPECT_NEAR(clip.duration(), p.duration_seconds, 1.0 / clip.frame_rate) << seconds;
    EXPECT_EQ(clip.skeleton.size(), db_->skeleton.size());
    for (const motion::Pose& pose : clip.frames)
      motion::check_pose(clip.skeleton, pose, "synthesised frame");
  }
}

TEST_F(Synthesis, FrameRateOptionIsRespected) {
  const RetrievalPlan p = plan(12.0);
  for (const double fps : {24.0, 60.0, 100.0}) {
    SynthesisOptions options;
    options.frame_rate = fps;
    const motion::Clip clip = synthesize_motion(*db_, p, options);
    EXPECT_DOUBLE_EQ(clip.frame_rate, fps);
    EXPECT_EQ(clip.frame_count(), static_cast<int>(std::lround(12.0 * fps)));
    EXPECT_NEAR(clip.duration(), p.duration_seconds, 1.0 / fps);
  }
}

TEST_F(Synthesis, RootAndRotationsAreContinuousAtJoins) {
  // In-clip reference: per-frame root steps and joint rotation steps of every node.
  double max_root_step = 0.0;
  std::vector<double> rotation_steps;
  for (int n = 0; n < static_cast<int>(db_->nodes.size()); ++n) {
    const motion::Clip c = node_clip(*db_, n);
    for (int f = 1; f < c.frame_count(); ++f) {
      const auto& a = c.frames[static_cast<std::size_t>(f - 1)];
      const auto& b = c.frames[static_cast<std::size_t>(f)];
      max_root_step = std::max(max_root_step, (root_position(b) - root_position(a)).norm());
      for (std::size_t j = 0; j < a.rotations.size(); ++j)
        rotation_steps.push_back(motion::angle_between_degrees(a.rotations[j], b.rotations[j]));
    }
  }
  const double p99 = percentile(rotation_steps, kPercentile);
  ASSERT_GT(max_root_step, 0.0);
  ASSERT_GT(p99, 0.0);

  int joins_checked = 0;
  double worst_root = 0.0, worst_join = 0.0, worst_window = 0.0;
  // Without foot locking (which pins the tiny takes' standing feet and with them the root, so the
  // root test would pass trivially) and with it.
  for (const bool locking : {false, true})
  for (const std::uint64_t seed : {0u, 1u, 2u, 3u}) {
    const RetrievalPlan p = plan(30.0, seed);
    SynthesisOptions options;
    options.foot_locking = locking;
    // The joins alone: the start's blend from the idle pose moves the root too (its own test).
    options.start_at_rest = false;
    const motion::Clip clip = synthesize_motion(*db_, p, options);
    const int window = static_cast<int>(std::lround(options.blend_seconds * clip.frame_rate));
    for (const int j : join_frames(p, clip.frame_rate)) {
      if (j <= 0 || j >= clip.frame_count()) continue;
      ++joins_checked;
      const auto& before = clip.frames[static_cast<std::size_t>(j - 1)];
      const auto& at = clip.frames[static_cast<std::size_t>(j)];
      const double root = (root_position(at) - root_position(before)).norm();
      const double rotation = max_rotation_step(before, at);
      if (!locking) worst_root = std::max(worst_root, root);
      worst_join = std::max(worst_join, rotation);
      EXPECT_LE(root, kRootJumpFactor * max_root_step) << "seed " << seed << " frame " << j;
      EXPECT_LE(rotation, kRotationJumpFactor * p99) << "seed " << seed << " frame " << j;
      for (int k = j + 1; k <= j + window && k < clip.frame_count(); ++k) {
        const double step = max_rotation_step(clip.frames[static_cast<std::size_t>(k - 1)],
                                              clip.frames[static_cast<std::size_t>(k)]);
        worst_window = std::max(worst_window, step);
        EXPECT_LE(step, kBlendWindowFactor * p99) << "seed " << seed << " frame " << k;
      }
    }
  }
  EXPECT_GT(joins_checked, 0);
  std::printf(
      "join smoothness over %d joins: root step without foot locking %.4g (in-clip max %.4g, ratio %.3f); rotation "
      "step at join %.3g deg, in blend window %.3g deg (in-clip p99 %.3g deg, ratios %.3f, %.3f)\n",
      joins_checked, worst_root, max_root_step, worst_root / max_root_step, worst_join,
      worst_window, p99, worst_join / p99, worst_window / p99);
}

TEST_F(Synthesis, MotionCalmsInPausesAndResumesSmoothly) {
  // A plan retrieved for 12 s of syllable pulses, given a pause from 4 to 8 s: synthesis calms
  // whatever plays there, here lively motion (for a real silence retrieval picks calm motion
  // already, and how much a low pass calms that depends on which).
  RetrievalInput input;
  input.duration_seconds = 12.0;
  input.onset_envelope = test::pulse_envelope(12.0, db_->frame_rate, 2.5);
  RetrievalPlan p = retrieve_motion(*db_, input);
  p.pauses = {{4.0, 8.0}};
  SynthesisOptions calm, lively;
  lively.pause_calm_seconds = 0.0;
  calm.foot_locking = lively.foot_locking = false;  // compare the motion itself
  const motion::Clip a = synthesize_motion(*db_, p, calm);
  const motion::Clip b = synthesize_motion(*db_, p, lively);
  const double fps = a.frame_rate;
  const int first = static_cast<int>(std::ceil(p.pauses[0].start_seconds * fps - 1e-9));
  const int end = static_cast<int>(std::ceil(p.pauses[0].end_seconds * fps - 1e-9));
  const int ramp = static_cast<int>(std::lround(calm.pause_ramp_seconds * fps));
  // Before the pause: the same motion.
  for (int f = 0; f < first; ++f)
    ASSERT_LT(max_rotation_step(a.frames[static_cast<std::size_t>(f)],
                                b.frames[static_cast<std::size_t>(f)]), 1e-9) << "frame " << f;
  // Inside it (after the ease-in): much less motion.
  const auto steps = [&](const motion::Clip& c, int from, int to) {
    double sum = 0.0;
    for (int f = from; f < to; ++f)
      sum += max_rotation_step(c.frames[static_cast<std::size_t>(f - 1)], c.frames[static_cast<std::size_t>(f)]);
    return sum / (to - from);
  };
  const double calmed = steps(a, first + ramp, end), original = steps(b, first + ramp, end);
  std::printf("rotation step in the pause: %.3g deg/frame calmed, %.3g as retrieved\n", calmed, original);
  ASSERT_GT(original, 0.0);
  EXPECT_LE(calmed, kCalmFraction * original);
  // Where it ends the motion resumes without a jump: steps as small as in-clip ones at joins.
  std::vector<double> rotation_steps;
  for (int n = 0; n < static_cast<int>(db_->nodes.size()); ++n) {
    const motion::Clip c = node_clip(*db_, n);
    for (int f = 1; f < c.frame_count(); ++f)
      rotation_steps.push_back(max_rotation_step(c.frames[static_cast<std::size_t>(f - 1)],
                                                 c.frames[static_cast<std::size_t>(f)]));
  }
  const double p99 = percentile(rotation_steps, kPercentile);
  for (int f = end; f <= end + ramp && f < a.frame_count(); ++f)
    EXPECT_LE(max_rotation_step(a.frames[static_cast<std::size_t>(f - 1)], a.frames[static_cast<std::size_t>(f)]),
              kBlendWindowFactor * p99)
        << "frame " << f;
  // After the resume: the retrieved motion again.
  for (int f = end + ramp; f < a.frame_count(); ++f)
    ASSERT_LT(max_rotation_step(a.frames[static_cast<std::size_t>(f)],
                                b.frames[static_cast<std::size_t>(f)]), 1e-6) << "frame " << f;
}

TEST_F(Synthesis, FootLockingPinsContactFeet) {
  const RetrievalPlan p = plan(20.0);
  SynthesisOptions locked, free;
  free.foot_locking = false;
  const motion::Clip a = synthesize_motion(*db_, p, locked);
  const motion::Clip b = synthesize_motion(*db_, p, free);
  // Contact frames as the free clip sees them: both feet low and slow (the tiny takes stand).
  const int foot = db_->bones.require(motion::Bone::left_foot);
  const auto skating = [&](const motion::Clip& clip) {
    double sum = 0.0;
    for (int f = 1; f < clip.frame_count(); ++f) {
      const auto w0 = motion::forward_kinematics(clip.skeleton, clip.frames[static_cast<std::size_t>(f - 1)]);
      const auto w1 = motion::forward_kinematics(clip.skeleton, clip.frames[static_cast<std::size_t>(f)]);
      Vec3 d = w1[static_cast<std::size_t>(foot)].position - w0[static_cast<std::size_t>(foot)].position;
      d.y() = 0.0;
      sum += d.norm() * clip.frame_rate;
    }
    return sum / (clip.frame_count() - 1);
  };
  const double locked_speed = skating(a), free_speed = skating(b);
  std::printf("left foot horizontal speed: %.4g without locking, %.4g with (units/s)\n",
              free_speed, locked_speed);
  ASSERT_GT(free_speed, 0.0);
  EXPECT_LE(locked_speed, kLockedSkatingFraction * free_speed);
}

TEST_F(Synthesis, LegIkHoldsContactFeetUnderTheSkatingBar) {
  SynthesisOptions free, root_only, ik;
  free.foot_locking = false;
  root_only.leg_ik = false;
  for (const MotionDatabase* db : {db_, shuffling_db_})
    for (const std::uint64_t seed : {0u, 1u, 2u}) {
      const RetrievalPlan p = plan(30.0, seed, db);
      double pinned_root = 0.0, pinned = 0.0;
      const double without = skating_cm_per_second(*db, synthesize_motion(*db, p, free));
      const double root =
          skating_cm_per_second(*db, synthesize_motion(*db, p, root_only), &pinned_root);
      const double with = skating_cm_per_second(*db, synthesize_motion(*db, p, ik), &pinned);
      std::printf(
          "%s seed %d: skating %.3g cm/s without locking, %.3g root only, %.3g with leg IK "
          "(%.0f%%, %.0f%% of contact frames pinned)\n",
          db == db_ ? "standing" : "shuffling", static_cast<int>(seed), without, root, with,
          100.0 * pinned_root, 100.0 * pinned);
      EXPECT_LT(with, kSkatingBarCmPerSecond) << "seed " << seed;
      EXPECT_LE(with, root) << "seed " << seed;
      // Root locking alone holds one foot at a time; with both feet down and sliding apart,
      // only IK holds them (what still moves is eased in and out of a lock).
      if (db == shuffling_db_) {
        EXPECT_GE(pinned, pinned_root + kIkPinnedGain) << "seed " << seed;
      }
    }
}

TEST_F(Synthesis, LegIkKeepsKneesForwardAndLockTransitionsSmooth) {
  SynthesisOptions root_only, ik;
  root_only.leg_ik = false;
  for (const std::uint64_t seed : {0u, 1u}) {
    const RetrievalPlan p = plan(30.0, seed, shuffling_db_);
    const motion::Clip a = synthesize_motion(*shuffling_db_, p, root_only);
    const motion::Clip b = synthesize_motion(*shuffling_db_, p, ik);
    const LegTracks ta = leg_tracks(*shuffling_db_, a), tb = leg_tracks(*shuffling_db_, b);
    double knee_step[2] = {0.0, 0.0}, reach_step[2] = {0.0, 0.0};
    int backwards = 0;
    for (int k = 0; k < 2; ++k)
      for (std::size_t f = 1; f < ta.hip[k].size(); ++f) {
        int i = 0;
        for (const LegTracks* t : {&ta, &tb}) {
          knee_step[i] = std::max(knee_step[i], std::abs(knee_angle_degrees(*t, k, f) -
                                                         knee_angle_degrees(*t, k, f - 1)));
          reach_step[i] =
              std::max(reach_step[i], std::abs((t->ankle[k][f] - t->hip[k][f]).norm() -
                                               (t->ankle[k][f - 1] - t->hip[k][f - 1]).norm()));
          ++i;
        }
        if (knee_bend(tb, k, f) <= 0.0) ++backwards;
      }
    std::printf(
        "seed %d: largest knee angle step %.3g deg/frame with IK, %.3g without; hip-ankle "
        "distance step %.3g, %.3g units\n",
        static_cast<int>(seed), knee_step[1], knee_step[0], reach_step[1], reach_step[0]);
    EXPECT_EQ(backwards, 0) << "seed " << seed;
    EXPECT_LE(knee_step[1], kIkStepFactor * knee_step[0]) << "seed " << seed;
    EXPECT_LE(reach_step[1], kIkStepFactor * reach_step[0]) << "seed " << seed;
    // IK turns the legs only: the root stays where root locking put it.
    for (std::size_t f = 0; f < a.frames.size(); ++f)
      ASSERT_EQ(root_position(a.frames[f]), root_position(b.frames[f])) << "frame " << f;
  }
}

TEST_F(Synthesis, ArmTurningIsLimited) {
  const RetrievalPlan p = plan(20.0, 1);
  SynthesisOptions off;
  off.max_arm_turn_degrees = 0.0;
  off.max_arm_turn_change_degrees = 0.0;
  const motion::Clip free = synthesize_motion(*db_, p, off);
  const motion::BoneMap& bones = db_->bones;
  const AngularMotion free_turning = angular_motion(free, bones);
  // The tiny takes turn slowly: under the default limits the output is the motion itself.
  const motion::Clip within = synthesize_motion(*db_, p);
  double largest = 0.0;
  for (int f = 0; f < free.frame_count(); ++f)
    for (std::size_t j = 0; j < free.frames[0].rotations.size(); ++j)
      largest = std::max(largest, motion::angle_between_degrees(free.frames[u(f)].rotations[j],
                                                                within.frames[u(f)].rotations[j]));
  ASSERT_LT(free_turning.max_speed, SynthesisOptions{}.max_arm_turn_degrees);
  EXPECT_LT(largest, 1e-6);
  // Limits under the motion's own speed bind exactly, at any frame rate (in 30 fps frames).
  for (const double fps : {30.0, 60.0}) {
    SynthesisOptions tight;
    tight.frame_rate = fps;
    tight.max_arm_turn_degrees = 0.5 * free_turning.max_speed;
    tight.max_arm_turn_change_degrees = 0.5 * free_turning.max_acceleration;
    const motion::Clip limited = synthesize_motion(*db_, p, tight);
    const AngularMotion turning = angular_motion(limited, bones);
    EXPECT_LE(turning.max_speed, tight.max_arm_turn_degrees * (1.0 + 1e-6)) << fps;
    EXPECT_LE(turning.max_acceleration, tight.max_arm_turn_change_degrees * (1.0 + 1e-6)) << fps;
    // Only the arms are touched: the spine and legs are the motion's.
    const motion::Clip reference = synthesize_motion(*db_, p, [&] {
      SynthesisOptions o = off;
      o.frame_rate = fps;
      return o;
    }());
    const int spine = bones.require(motion::Bone::spine);
    const int knee = bones.require(motion::Bone::left_lower_leg);
    for (int f = 0; f < limited.frame_count(); ++f)
      for (int j : {spine, knee})
        EXPECT_LT(motion::angle_between_degrees(limited.frames[u(f)].rotations[u(j)],
                                                reference.frames[u(f)].rotations[u(j)]),
                  1e-9);
  }
}

TEST_F(Synthesis, BeatsFollowTheLoudness) {
  RetrievalPlan p = plan(20.0, 1);
  // Loud for the first 10 s, quiet for the rest.
  p.loudness.assign(static_cast<std::size_t>(20.0 * db_->frame_rate), 0.25f);
  std::fill(p.loudness.begin(), p.loudness.begin() + static_cast<long>(10.0 * db_->frame_rate), 1.0f);
  SynthesisOptions off;
  off.loudness_gain = 0.0;
  const motion::Clip plain = synthesize_motion(*db_, p, off);
  const motion::Clip following = synthesize_motion(*db_, p);
  const motion::Pose idle = idle_pose(*db_);
  const int elbow = db_->bones.require(motion::Bone::right_lower_arm);
  const int shoulder = db_->bones.require(motion::Bone::right_upper_arm);
  // The arm's mean turn away from the idle pose over [from, to) seconds.
  const auto away = [&](const motion::Clip& clip, double from, double to) {
    double sum = 0.0;
    int n = 0;
    for (int f = static_cast<int>(from * clip.frame_rate); f < static_cast<int>(to * clip.frame_rate); ++f, ++n)
      for (const int j : {elbow, shoulder})
        sum += motion::angle_between_degrees(clip.frames[u(f)].rotations[u(j)], idle.rotations[u(j)]);
    return sum / n;
  };
  // The loud half's mean level is 1.6 times the speaking mean (0.625): its beats grow, up to
  // 1.5 times; the quiet half's (0.4 of it) shrink to half.
  EXPECT_GT(away(following, 2.0, 8.0), 1.3 * away(plain, 2.0, 8.0));
  EXPECT_LT(away(following, 12.0, 18.0), 0.7 * away(plain, 12.0, 18.0));
  // Without an envelope nothing changes.
  p.loudness.clear();
  const motion::Clip none = synthesize_motion(*db_, p);
  for (int f = 0; f < none.frame_count(); f += 7)
    EXPECT_LT(motion::angle_between_degrees(none.frames[u(f)].rotations[u(elbow)],
                                            plain.frames[u(f)].rotations[u(elbow)]),
              1e-9);
}

TEST_F(Synthesis, StartsAndEndsAtRest) {
  const RetrievalPlan p = plan(8.0, 2);
  const motion::Pose idle = idle_pose(*db_);
  SynthesisOptions options;
  options.foot_locking = false;  // leg IK would move the legs off the idle pose
  options.max_arm_turn_degrees = options.max_arm_turn_change_degrees = 0.0;
  const motion::Clip clip = synthesize_motion(*db_, p, options);
  const int n = clip.frame_count();
  const int hold = static_cast<int>(std::lround(options.rest_hold_seconds * clip.frame_rate));
  // Every joint but the root (placed on the first frame's heading) in its idle rotation, held at
  // the start and at the end.
  double start = 0.0, end = 0.0;
  for (std::size_t j = 1; j < idle.rotations.size(); ++j) {
    for (int f = 0; f < hold; ++f) {
      start = std::max(start, motion::angle_between_degrees(clip.frames[u(f)].rotations[j], idle.rotations[j]));
      end = std::max(end, motion::angle_between_degrees(clip.frames[u(n - 1 - f)].rotations[j], idle.rotations[j]));
    }
  }
  EXPECT_LT(start, 1e-6);
  EXPECT_LT(end, 1e-6);
  const RestAtEnds rest = rest_at_ends(clip, db_->bones);
  EXPECT_TRUE(rest.starts_at_rest) << rest.start_still_seconds << " s, height " << rest.start_hand_height;
  EXPECT_TRUE(rest.ends_at_rest) << rest.end_still_seconds << " s, height " << rest.end_hand_height;
  // Off, the clip starts where the plan's first node is (on a plan whose first node does not
  // start at the idle pose).
  SynthesisOptions off = options;
  off.start_at_rest = off.end_at_rest = false;
  double moved = 0.0;
  for (std::uint64_t seed = 2; seed < 12 && moved <= 1.0; ++seed) {
    const RetrievalPlan q = plan(8.0, seed);
    const motion::Clip free = synthesize_motion(*db_, q, off);
    const motion::Clip rested = synthesize_motion(*db_, q, options);
    moved = 0.0;
    for (std::size_t j = 1; j < idle.rotations.size(); ++j)
      moved = std::max(moved, motion::angle_between_degrees(free.frames[0].rotations[j],
                                                            rested.frames[0].rotations[j]));
  }
  EXPECT_GT(moved, 1.0);
  // The idle pose is among the database's stillest frames, the hands low.
  const std::vector<int> joints = {db_->bones.require(motion::Bone::left_hand)};
  double lowest = 1e9, highest = -1e9;
  std::vector<motion::Transform> world;
  for (const motion::Pose& pose : db_->frames) {
    world = motion::forward_kinematics(db_->skeleton, pose);
    const double h = world[u(joints[0])].position.y() - world[0].position.y();
    lowest = std::min(lowest, h);
    highest = std::max(highest, h);
  }
  world = motion::forward_kinematics(db_->skeleton, idle);
  const double idle_height = world[u(joints[0])].position.y() - world[0].position.y();
  EXPECT_LT(idle_height, lowest + 0.25 * (highest - lowest));
}

// A rig unlike the shared ones (issue 18, item 6): 22 joints with tangled joint frames,
// centimetres, Z up, 60 fps, built, retrieved, synthesised and measured end to end.
TEST(SynthesisOtherRig, ZUpCentimetresAt60Fps) {
  const motion::test::BandaiLike rig = motion::test::make_bandai_like_skeleton();
  const auto dir = orate::test::temp_dir("body_synthesis_z_up");
  const Quat y_to_z(Eigen::AngleAxisd(std::numbers::pi / 2.0, Vec3::UnitX()));
  for (unsigned k = 0; k < 3; ++k) {
    motion::Clip take = motion::test::make_wavy_clip(rig.skeleton, rig.standing_pose, 6 * 60, 60.0, 15.0, 11 + k);
    for (motion::Pose& pose : take.frames) {
      pose.rotations[0] = (y_to_z * pose.rotations[0]).normalized();
      pose.translations[0] = y_to_z * pose.translations[0];
    }
    motion::write_bvh(dir / ("take_" + std::to_string(k) + ".bvh"), take);
  }
  BuildOptions build;
  build.frame_rate = 60.0;
  const MotionDatabase db = build_motion_database(dir, build);
  EXPECT_NEAR(db.up.z(), 1.0, 1e-6);
  ASSERT_EQ(db.skeleton.size(), 22);
  RetrievalInput input;
  input.duration_seconds = 8.0;
  input.onset_envelope = test::pulse_envelope(8.0, db.frame_rate, 2.5);
  const RetrievalPlan plan = retrieve_motion(db, input);
  const motion::Clip clip = synthesize_motion(db, plan);
  ASSERT_EQ(clip.frame_count(), 480);
  EXPECT_DOUBLE_EQ(clip.frame_rate, 60.0);
  for (const motion::Pose& pose : clip.frames) motion::check_pose(clip.skeleton, pose, "z-up frame");
  // The turning limits hold in 30 fps frames at 60 fps.
  const AngularMotion turning = angular_motion(clip, db.bones);
  const SynthesisOptions defaults;
  EXPECT_LE(turning.max_speed, defaults.max_arm_turn_degrees * (1.0 + 1e-6));
  EXPECT_LE(turning.max_acceleration, defaults.max_arm_turn_change_degrees * (1.0 + 1e-6));
  // It starts and ends in the database's idle pose, held still (the rig's T-pose arms are not
  // low, so only the stillness is asked for).
  BodyEvalOptions measure;
  measure.up = db.up;
  const RestAtEnds rest = rest_at_ends(clip, db.bones, measure);
  EXPECT_GE(rest.start_still_seconds, defaults.rest_hold_seconds - 1e-9);
  EXPECT_GE(rest.end_still_seconds, defaults.rest_hold_seconds - 1e-9);
}

TEST_F(Synthesis, BadInputsAreClearErrors) {
  RetrievalPlan empty;
  empty.duration_seconds = 3.0;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, empty); }), HasSubstr("no nodes"));

  RetrievalPlan p = plan(5.0);
  SynthesisOptions bad;
  bad.frame_rate = -1.0;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, p, bad); }), HasSubstr("frame_rate"));
  bad = {};
  bad.blend_seconds = 5.0;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, p, bad); }), HasSubstr("blend_seconds"));
  bad = {};
  bad.contact_speed = NAN;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, p, bad); }), HasSubstr("contact_speed"));
  bad = {};
  bad.contact_min_seconds = -0.1;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, p, bad); }),
              HasSubstr("contact_min_seconds"));
  bad = {};
  bad.lock_blend_seconds = 1.5;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, p, bad); }),
              HasSubstr("lock_blend_seconds"));
  bad = {};
  bad.pause_calm_seconds = 6.0;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, p, bad); }),
              HasSubstr("pause_calm_seconds"));
  bad = {};
  bad.loudness_gain = 2.5;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, p, bad); }), HasSubstr("loudness_gain"));
  bad = {};
  bad.pause_ramp_seconds = -1.0;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, p, bad); }),
              HasSubstr("pause_ramp_seconds"));
  bad = {};
  bad.max_arm_turn_degrees = 200.0;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, p, bad); }),
              HasSubstr("max_arm_turn_degrees"));
  bad = {};
  bad.rest_blend_seconds = 3.0;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, p, bad); }),
              HasSubstr("rest_blend_seconds"));
  bad = {};
  bad.max_arm_turn_change_degrees = -1.0;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, p, bad); }),
              HasSubstr("max_arm_turn_change_degrees"));

  RetrievalPlan wrong = p;
  wrong.nodes.front().node = static_cast<int>(db_->nodes.size());
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, wrong); }), HasSubstr("names node"));
  wrong = p;
  wrong.nodes.front().warp = 0.0;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, wrong); }), HasSubstr("warp"));
  wrong = p;
  wrong.pauses = {{2.0, 1.0}};
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, wrong); }),
              HasSubstr("plan pause 0 spans [2, 1) s"));
  wrong = p;
  wrong.duration_seconds = 0.0;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, wrong); }), HasSubstr("duration"));
}

}  // namespace
}  // namespace orate::body
