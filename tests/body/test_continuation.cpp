// Continuing a plan (streaming phrase by phrase): RetrievalOptions::start_node and
// SynthesisContinuation (docs/motion-db.md, "Continuing a plan (streaming)").
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "body_test_support.hpp"
#include "orate/body/retrieval.hpp"
#include "orate/body/synthesis.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/analysis.hpp"
#include "orate/motion/bone_map.hpp"
#include "test_data.hpp"

namespace orate::body {
namespace {

using ::testing::HasSubstr;
using motion::Quat;
using motion::Vec3;

constexpr double kTimeTolerance = 1e-9;
// The jump across the boundary of a continued clip may exceed the largest per-frame step inside
// the two clips by this fraction (the extrapolated local rotations are not exactly the world
// step repeated).
constexpr double kBoundaryStepTolerance = 0.05;
// A boundary's change of per-frame velocity (world positions) may be this many times the largest
// one inside the clips (the blend starts at the previous step, as at any join).
constexpr double kBoundaryAccelerationFactor = 2.0;
// The previous phrase ended turned and moved away from the database's origin (the speaker
// turned and stepped over earlier phrases): this much about up, this many leg lengths.
constexpr double kTurnDegrees = 70.0;
constexpr double kShiftLegLengths = 1.5;
// Root steps and turns below these count as none (the tiny takes stand still: their in-clip
// root steps are rounding noise).
constexpr double kStillLegLengths = 1e-9;
constexpr double kStillDegrees = 1e-6;

std::size_t u(int i) { return static_cast<std::size_t>(i); }

bool has_edge(const MotionDatabase& db, int from, int to) {
  for (const MotionEdge& e : db.out_edges(from))
    if (e.to == to) return true;
  return false;
}

double edge_cost(const MotionDatabase& db, int from, int to) {
  for (const MotionEdge& e : db.out_edges(from))
    if (e.to == to) return e.cost;
  return INFINITY;
}

// Per frame: the world positions of the hips and hands, and the heading frame.
struct Tracks {
  std::vector<std::vector<Vec3>> joints;  // per tracked joint, per frame
  std::vector<motion::Transform> heading;
};

void append_tracks(const MotionDatabase& db, const motion::Clip& clip, Tracks& t) {
  using motion::Bone;
  const Bone tracked[] = {Bone::hips, Bone::left_hand, Bone::right_hand};
  t.joints.resize(std::size(tracked));
  std::vector<motion::Transform> world;
  for (const motion::Pose& pose : clip.frames) {
    motion::forward_kinematics(clip.skeleton, pose, world);
    for (std::size_t k = 0; k < std::size(tracked); ++k)
      t.joints[k].push_back(world[u(db.bones.require(tracked[k]))].position);
    t.heading.push_back(motion::heading_frame(world, db.bones, db.up));
  }
}

// Largest per-frame steps of the tracked joints, of the heading frame's origin and of its
// facing (degrees), and of the joints' per-frame velocity, over frames [begin, end) of `t`
// (each step into a frame of the range from the frame before it, both inside the range).
struct Steps {
  double joint = 0.0, root = 0.0, turn = 0.0, acceleration = 0.0;
};

Steps max_steps(const Tracks& t, int begin, int end) {
  Steps s;
  for (int f = begin + 1; f < end; ++f) {
    for (const auto& track : t.joints) {
      s.joint = std::max(s.joint, (track[u(f)] - track[u(f - 1)]).norm());
      if (f >= begin + 2)
        s.acceleration = std::max(
            s.acceleration, (track[u(f)] - 2.0 * track[u(f - 1)] + track[u(f - 2)]).norm());
    }
    s.root = std::max(s.root, (t.heading[u(f)].position - t.heading[u(f - 1)].position).norm());
    s.turn = std::max(s.turn, motion::angle_between_degrees(t.heading[u(f)].rotation,
                                                            t.heading[u(f - 1)].rotation));
  }
  return s;
}

// Moves and turns a whole clip on the ground plane (its root joints), as if the speaker had
// turned and stepped before it.
void move_clip(const MotionDatabase& db, motion::Clip& clip, double degrees, double distance) {
  const Vec3 up = db.up.normalized();
  const Quat turn(Eigen::AngleAxisd(degrees * std::numbers::pi / 180.0, up));
  Vec3 side = up.unitOrthogonal();
  for (motion::Pose& pose : clip.frames)
    for (int j = 0; j < clip.skeleton.size(); ++j) {
      if (clip.skeleton.joint(j).parent != -1) continue;
      pose.translations[u(j)] = turn * pose.translations[u(j)] + distance * db.leg_length * side;
      pose.rotations[u(j)] = (turn * pose.rotations[u(j)]).normalized();
    }
}

class Continuation : public test::TinyDatabaseTest {};

TEST_F(Continuation, FirstNodeFollowsTheStartNodeOverAnEdge) {
  const double sigma = db_->report.sigma > 0.0 ? db_->report.sigma : 1.0;
  int plans = 0;
  for (int start = 0; start < static_cast<int>(db_->nodes.size()); ++start)
    for (const std::uint64_t seed : {0u, 1u}) {
      RetrievalOptions options;
      options.seed = seed;
      options.start_node = start;
      options.max_lead_seconds = 2.0;  // not used by a continuation
      const RetrievalPlan plan = retrieve_motion(*db_, speech(6.0), options);
      ASSERT_FALSE(plan.nodes.empty());
      const PlannedNode& first = plan.nodes.front();
      EXPECT_EQ(first.start_seconds, 0.0) << "start node " << start;
      EXPECT_TRUE(has_edge(*db_, start, first.node))
          << "no edge " << start << " -> " << first.node;
      EXPECT_NEAR(first.transition_cost, edge_cost(*db_, start, first.node) / sigma, 1e-6);
      // The rest of the plan: contiguous, along edges, covering the speech.
      EXPECT_NEAR(plan.nodes.back().end_seconds, 6.0, kTimeTolerance);
      for (std::size_t i = 0; i + 1 < plan.nodes.size(); ++i) {
        EXPECT_NEAR(plan.nodes[i].end_seconds, plan.nodes[i + 1].start_seconds, kTimeTolerance);
        EXPECT_TRUE(has_edge(*db_, plan.nodes[i].node, plan.nodes[i + 1].node));
      }
      ++plans;
    }
  EXPECT_GT(plans, 0);
}

TEST_F(Continuation, TheStartEdgeCountsAsAJoin) {
  // The plan's total is the sum of its slots' weighted costs, the first slot's edge out of the
  // start node included (lambda_t * transition_cost), as any join's.
  const double fps = db_->frame_rate;
  const int speech_frames = static_cast<int>(std::lround(4.0 * fps));
  int plans = 0, costly_starts = 0;
  for (int start = 0; start < static_cast<int>(db_->nodes.size()); ++start)
    for (const double lambda_t : {0.2, 2.0}) {
      RetrievalOptions options;
      options.start_node = start;
      options.lambda_t = lambda_t;
      const RetrievalPlan plan = retrieve_motion(*db_, speech(4.0), options);
      double total = 0.0;
      for (const PlannedNode& p : plan.nodes) {
        const int first = static_cast<int>(std::lround(p.start_seconds * fps));
        const int length = static_cast<int>(std::lround(
            p.warp * db_->nodes[static_cast<std::size_t>(p.node)].frame_count()));
        total += options.lambda_t * p.transition_cost + options.lambda_s * p.semantic_cost +
                 options.lambda_r * p.rhythm_cost * length / fps;
        if (first + length > speech_frames)
          total += kOverrunCost * (first + length - speech_frames) / static_cast<double>(length);
      }
      EXPECT_NEAR(plan.total_cost, total, 1e-6) << "start node " << start;
      if (plan.nodes.front().transition_cost > 0.0) ++costly_starts;
      ++plans;
    }
  std::printf("%d of %d continued plans enter over an edge of non-zero cost\n", costly_starts,
              plans);
  EXPECT_GT(costly_starts, 0);
  // The search weighs it: at the optimum (no noise) a larger lambda_t never buys more transition
  // cost, the first edge included.
  for (int start = 0; start < static_cast<int>(db_->nodes.size()); ++start) {
    double transitions[2] = {0.0, 0.0};
    int i = 0;
    for (const double lambda_t : {0.2, 20.0}) {
      RetrievalOptions options;
      options.start_node = start;
      options.lambda_t = lambda_t;
      options.temperature = 0.0;
      for (const PlannedNode& p : retrieve_motion(*db_, speech(4.0), options).nodes)
        transitions[i] += p.transition_cost;
      ++i;
    }
    EXPECT_LE(transitions[1], transitions[0] + 1e-6) << "start node " << start;
  }
}

TEST_F(Continuation, AStartNodeWithoutExitsLeavesTheFirstNodeFree) {
  // A copy of the database in which node 0 has no exits.
  MotionDatabase db = *db_;
  const auto removed = db.edge_offsets[1] - db.edge_offsets[0];
  ASSERT_GT(removed, 0);
  db.edges.erase(db.edges.begin(), db.edges.begin() + static_cast<std::ptrdiff_t>(removed));
  for (std::size_t i = 1; i < db.edge_offsets.size(); ++i) db.edge_offsets[i] -= removed;
  ASSERT_TRUE(db.out_edges(0).empty());
  RetrievalOptions options;
  options.start_node = 0;
  const RetrievalPlan plan = retrieve_motion(db, speech(6.0), options);
  ASSERT_FALSE(plan.nodes.empty());
  EXPECT_EQ(plan.nodes.front().start_seconds, 0.0);
  EXPECT_EQ(plan.nodes.front().transition_cost, 0.0);
  EXPECT_NEAR(plan.nodes.back().end_seconds, 6.0, kTimeTolerance);
}

TEST_F(Continuation, WithoutStartNodeThePlanIsUnchanged) {
  RetrievalOptions plain, explicit_none;
  explicit_none.start_node = std::nullopt;
  for (const std::uint64_t seed : {0u, 3u}) {
    plain.seed = explicit_none.seed = seed;
    const RetrievalPlan a = retrieve_motion(*db_, speech(9.0), plain);
    const RetrievalPlan b = retrieve_motion(*db_, speech(9.0), explicit_none);
    ASSERT_EQ(a.nodes.size(), b.nodes.size());
    EXPECT_EQ(a.total_cost, b.total_cost);
    for (std::size_t i = 0; i < a.nodes.size(); ++i) {
      EXPECT_EQ(a.nodes[i].node, b.nodes[i].node);
      EXPECT_EQ(a.nodes[i].start_seconds, b.nodes[i].start_seconds);
      EXPECT_EQ(a.nodes[i].warp, b.nodes[i].warp);
    }
    EXPECT_EQ(a.nodes.front().transition_cost, 0.0);
    // Without the continuation's clip the synthesis is the same too.
    const motion::Clip x = synthesize_motion(*db_, a);
    const motion::Clip y = synthesize_motion(*db_, a, {}, nullptr);
    ASSERT_EQ(x.frame_count(), y.frame_count());
    for (std::size_t f = 0; f < x.frames.size(); ++f)
      for (std::size_t j = 0; j < x.frames[f].rotations.size(); ++j) {
        ASSERT_EQ(x.frames[f].rotations[j].coeffs(), y.frames[f].rotations[j].coeffs());
        ASSERT_EQ(x.frames[f].translations[j], y.frames[f].translations[j]);
      }
  }
}

TEST_F(Continuation, ContinuedClipsRunOnAcrossTheBoundary) {
  int pairs = 0;
  double worst_ratio = 0.0, worst_without = 0.0;
  for (const double fps : {0.0, 60.0})
    for (const std::uint64_t seed : {0u, 1u, 2u}) {
      SynthesisOptions synthesis;
      synthesis.frame_rate = fps;
      // As the live server's pieces: the first does not settle at its end; the clip made without
      // the continuation does not start from rest either, so its boundary jumps.
      synthesis.start_at_rest = synthesis.end_at_rest = false;
      // Phrase A, then phrase B continuing it.
      RetrievalOptions options;
      options.seed = seed;
      const RetrievalPlan plan_a = retrieve_motion(*db_, speech(5.3), options);
      motion::Clip a = synthesize_motion(*db_, plan_a, synthesis);
      move_clip(*db_, a, kTurnDegrees, kShiftLegLengths);
      ASSERT_GE(a.frame_count(), 2);
      options.seed = seed + 10;
      options.start_node = plan_a.nodes.back().node;
      const RetrievalPlan plan_b = retrieve_motion(*db_, speech(4.1), options);
      const SynthesisContinuation from{a.frames.back(), a.frames[a.frames.size() - 2]};
      const motion::Clip b = synthesize_motion(*db_, plan_b, synthesis, &from);
      ASSERT_GE(b.frame_count(), 2);
      EXPECT_DOUBLE_EQ(b.frame_rate, a.frame_rate);
      // The same phrase B without the continuation (neither start node nor previous frames).
      options.start_node = std::nullopt;
      const motion::Clip c =
          synthesize_motion(*db_, retrieve_motion(*db_, speech(4.1), options), synthesis);

      Tracks t;
      append_tracks(*db_, a, t);
      append_tracks(*db_, b, t);
      const int boundary = a.frame_count();
      const int count = boundary + b.frame_count();
      Steps inside = max_steps(t, 0, boundary);
      const Steps in_b = max_steps(t, boundary, count);
      inside.joint = std::max(inside.joint, in_b.joint);
      inside.root = std::max(inside.root, in_b.root);
      inside.turn = std::max(inside.turn, in_b.turn);
      inside.acceleration = std::max(inside.acceleration, in_b.acceleration);
      const Steps across = max_steps(t, boundary - 2, boundary + 2);
      ASSERT_GT(inside.joint, 0.0);
      EXPECT_LE(across.joint, (1.0 + kBoundaryStepTolerance) * inside.joint)
          << "fps " << fps << " seed " << seed;
      EXPECT_LE(across.root,
                (1.0 + kBoundaryStepTolerance) * inside.root + kStillLegLengths * db_->leg_length)
          << "fps " << fps << " seed " << seed;
      EXPECT_LE(across.turn, (1.0 + kBoundaryStepTolerance) * inside.turn + kStillDegrees)
          << "fps " << fps << " seed " << seed;
      EXPECT_LE(across.acceleration, kBoundaryAccelerationFactor * inside.acceleration)
          << "fps " << fps << " seed " << seed;

      // Without the continuation B starts where the database's takes stand: a jump.
      Tracks u_tracks;
      append_tracks(*db_, a, u_tracks);
      append_tracks(*db_, c, u_tracks);
      const Steps jump = max_steps(u_tracks, boundary - 1, boundary + 1);
      EXPECT_GT(jump.joint, (1.0 + kBoundaryStepTolerance) * inside.joint)
          << "fps " << fps << " seed " << seed;
      EXPECT_GT(jump.root, 0.5 * kShiftLegLengths * db_->leg_length)
          << "fps " << fps << " seed " << seed;
      EXPECT_GT(jump.turn, 0.5 * kTurnDegrees) << "fps " << fps << " seed " << seed;
      worst_ratio = std::max(worst_ratio, across.joint / inside.joint);
      worst_without = std::max(worst_without, jump.joint / inside.joint);
      ++pairs;
    }
  EXPECT_GT(pairs, 0);
  std::printf("continuation: largest boundary step %.3f x the in-clip max (without it %.1f x)\n",
              worst_ratio, worst_without);
}

TEST_F(Continuation, PosesRunOnAlsoThroughAPauseAcrossTheBoundary) {
  // The previous clip where the database's takes stand (not moved), foot locking off: the poses
  // themselves. Also with a pause spanning the boundary (A's last and B's first second silent:
  // both calmed). Without the continuation B's first node starts from its own first pose.
  double worst = 0.0, worst_without = 0.0;
  for (const bool pause : {false, true})
    for (const std::uint64_t seed : {0u, 1u, 2u, 3u}) {
      SynthesisOptions synthesis;
      synthesis.foot_locking = false;
      synthesis.start_at_rest = synthesis.end_at_rest = false;  // as above
      RetrievalOptions options;
      options.seed = seed;
      RetrievalInput input_a = speech(3.7), input_b = speech(3.9);
      if (pause) {
        const auto second = static_cast<std::ptrdiff_t>(std::lround(db_->frame_rate));
        std::fill(input_a.onset_envelope.end() - second, input_a.onset_envelope.end(), 0.0f);
        std::fill(input_b.onset_envelope.begin(), input_b.onset_envelope.begin() + second, 0.0f);
      }
      const RetrievalPlan plan_a = retrieve_motion(*db_, input_a, options);
      const motion::Clip a = synthesize_motion(*db_, plan_a, synthesis);
      options.start_node = plan_a.nodes.back().node;
      const RetrievalPlan plan_b = retrieve_motion(*db_, input_b, options);
      if (pause) {
        ASSERT_FALSE(plan_a.pauses.empty());
        ASSERT_FALSE(plan_b.pauses.empty());
        EXPECT_EQ(plan_b.pauses.front().start_seconds, 0.0);
      }
      const SynthesisContinuation from{a.frames.back(), a.frames[a.frames.size() - 2]};
      const motion::Clip b = synthesize_motion(*db_, plan_b, synthesis, &from);
      const motion::Clip c = synthesize_motion(*db_, plan_b, synthesis);
      Tracks with, without;
      append_tracks(*db_, a, with);
      append_tracks(*db_, b, with);
      append_tracks(*db_, a, without);
      append_tracks(*db_, c, without);
      const int boundary = a.frame_count();
      const int count = static_cast<int>(with.heading.size());
      const double inside =
          std::max(max_steps(with, 0, boundary).joint, max_steps(with, boundary, count).joint);
      ASSERT_GT(inside, 0.0);
      const double across = max_steps(with, boundary - 2, boundary + 2).joint;
      EXPECT_LE(across, (1.0 + kBoundaryStepTolerance) * inside)
          << "seed " << seed << (pause ? " with the pause" : "");
      worst = std::max(worst, across / inside);
      worst_without =
          std::max(worst_without, max_steps(without, boundary - 1, boundary + 1).joint / inside);
    }
  std::printf("poses: largest boundary step %.3f x the in-clip max (without the continuation "
              "%.2f x)\n", worst, worst_without);
  // The bound catches a clip that does not continue.
  EXPECT_GT(worst_without, 1.0 + kBoundaryStepTolerance);
}

TEST_F(Continuation, BadInputsAreClearErrors) {
  for (const int start : {-1, static_cast<int>(db_->nodes.size())}) {
    RetrievalOptions options;
    options.start_node = start;
    EXPECT_THAT(test::error_of([&] { retrieve_motion(*db_, speech(3.0), options); }),
                HasSubstr("start_node"));
  }
  const RetrievalPlan plan = retrieve_motion(*db_, speech(3.0));
  const motion::Pose rest = db_->skeleton.rest_pose();
  SynthesisContinuation from{rest, rest};
  from.last.rotations.pop_back();
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, plan, {}, &from); }),
              HasSubstr("continuation's last pose"));
  from = {rest, rest};
  from.before_last.translations[0].x() = NAN;
  EXPECT_THAT(test::error_of([&] { synthesize_motion(*db_, plan, {}, &from); }),
              HasSubstr("continuation's before_last pose"));
  // A still previous pose (both frames the same) is fine.
  from = {rest, rest};
  const motion::Clip clip = synthesize_motion(*db_, plan, {}, &from);
  EXPECT_EQ(clip.frame_count(), static_cast<int>(std::lround(3.0 * db_->frame_rate)));
}

}  // namespace
}  // namespace orate::body

