#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "body_test_support.hpp"
#include "orate/body/retrieval.hpp"
#include "orate/body/synthesis.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/bone_map.hpp"
#include "test_data.hpp"

namespace orate::body {
namespace {

using ::testing::HasSubstr;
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
// With foot locking a contact foot's horizontal speed falls to (nearly) zero: at most this
// fraction of its speed without locking.
constexpr double kLockedSkatingFraction = 0.1;

Vec3 root_position(const motion::Pose& pose) { return pose.translations[0]; }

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
  }
  static void TearDownTestSuite() { delete db_; }
  static RetrievalPlan plan(double seconds, std::uint64_t seed = 0) {
    RetrievalInput input;
    input.duration_seconds = seconds;
    input.onset_envelope = test::pulse_envelope(seconds, db_->frame_rate, 2.5);
    RetrievalOptions options;
    options.seed = seed;
    return retrieve_motion(*db_, input, options);
  }
  static MotionDatabase* db_;
};
MotionDatabase* Synthesis::db_ = nullptr;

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

  RetrievalPlan wrong = p;
  wrong.nodes.front().node = static_cast<int>(db_->nodes.size());
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, wrong); }), HasSubstr("names node"));
  wrong = p;
  wrong.nodes.front().warp = 0.0;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, wrong); }), HasSubstr("warp"));
  wrong = p;
  wrong.duration_seconds = 0.0;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, wrong); }), HasSubstr("duration"));
}

}  // namespace
}  // namespace orate::body
