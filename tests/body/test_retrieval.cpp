#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "body_test_support.hpp"
#include "orate/body/build.hpp"
#include "orate/body/retrieval.hpp"
#include "orate/core/error.hpp"
#include "test_data.hpp"

namespace orate::body {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kTimeTolerance = 1e-9;         // slot boundaries are exact frame times
constexpr double kWarpTolerance = 1e-9;
constexpr double kSemanticStrokeTolerance = 0.3;  // seconds (issue 4: semantic coverage)

bool has_edge(const MotionDatabase& db, int from, int to) {
  for (const MotionEdge& e : db.out_edges(from))
    if (e.to == to) return true;
  return false;
}

// The plan covers [0, duration] contiguously (its first node may start up to max_lead_seconds
// before the speech), follows graph edges and keeps the warp bounds.
void expect_valid(const MotionDatabase& db, const RetrievalPlan& plan, double duration,
                  const RetrievalOptions& options = {}) {
  ASSERT_FALSE(plan.nodes.empty());
  EXPECT_LE(plan.nodes.front().start_seconds, kTimeTolerance);
  EXPECT_GE(plan.nodes.front().start_seconds, -options.max_lead_seconds - kTimeTolerance);
  EXPECT_GT(plan.nodes.front().end_seconds, 0.0);
  EXPECT_NEAR(plan.nodes.back().end_seconds, duration, kTimeTolerance);
  EXPECT_DOUBLE_EQ(plan.duration_seconds, duration);
  EXPECT_TRUE(std::isfinite(plan.total_cost));
  for (std::size_t i = 0; i < plan.nodes.size(); ++i) {
    const PlannedNode& p = plan.nodes[i];
    ASSERT_GE(p.node, 0);
    ASSERT_LT(p.node, static_cast<int>(db.nodes.size()));
    EXPECT_LT(p.start_seconds, p.end_seconds);
    EXPECT_GE(p.warp, options.min_warp - kWarpTolerance);
    EXPECT_LE(p.warp, options.max_warp + kWarpTolerance);
    EXPECT_GE(p.node_frames, 1);
    EXPECT_LE(p.node_frames, db.nodes[static_cast<std::size_t>(p.node)].frame_count());
    EXPECT_GE(p.rhythm_cost, 0.0);
    EXPECT_GE(p.semantic_cost, 0.0);
    if (i + 1 < plan.nodes.size()) {
      EXPECT_EQ(p.node_frames, db.nodes[static_cast<std::size_t>(p.node)].frame_count());
      EXPECT_NEAR(p.end_seconds, plan.nodes[i + 1].start_seconds, kTimeTolerance);
      EXPECT_TRUE(has_edge(db, p.node, plan.nodes[i + 1].node))
          << "no edge " << p.node << " -> " << plan.nodes[i + 1].node;
    }
  }
}

double stroke_seconds(const MotionDatabase& db, const PlannedNode& p) {
  return planned_time(db, p, db.nodes[static_cast<std::size_t>(p.node)].stroke_frame);
}

class Retrieval : public test::TinyDatabaseTest {};

TEST_F(Retrieval, PlanCoversTheSpeechAlongGraphEdges) {
  for (const double seconds : {10.0, 23.47}) {
    const RetrievalPlan plan = retrieve_motion(*db_, speech(seconds));
    expect_valid(*db_, plan, seconds);
    EXPECT_GT(plan.nodes.size(), 3u);
    EXPECT_TRUE(plan.fallback_cues.empty());
    for (const PlannedNode& p : plan.nodes) EXPECT_FALSE(p.cue.has_value());
  }
}

TEST_F(Retrieval, WithoutCuesNoSemanticGestureIsPlayed) {
  const RetrievalPlan plan = retrieve_motion(*db_, speech(15.0));
  for (const PlannedNode& p : plan.nodes)
    EXPECT_FALSE(db_->nodes[static_cast<std::size_t>(p.node)].kind.has_value()) << p.start_seconds;
}

TEST_F(Retrieval, SemanticCueGetsItsKindWithTheStrokeOnTime) {
  for (const double cue_time : {1.0, 4.2, 8.7}) {
    RetrievalInput input = speech(10.0);
    input.cues = {{text::SemanticKind::thanks, cue_time, 3, 2}};
    const RetrievalPlan plan = retrieve_motion(*db_, input);
    expect_valid(*db_, plan, 10.0);
    int performed = 0;
    for (const PlannedNode& p : plan.nodes) {
      const auto& kind = db_->nodes[static_cast<std::size_t>(p.node)].kind;
      if (!kind) continue;
      ++performed;
      EXPECT_EQ(*kind, text::SemanticKind::thanks);
      ASSERT_TRUE(p.cue.has_value());
      EXPECT_EQ(*p.cue, 0u);
      EXPECT_NEAR(stroke_seconds(*db_, p), cue_time, kSemanticStrokeTolerance) << "cue " << cue_time;
      EXPECT_LT(p.semantic_cost, 1.0);  // within one stroke tolerance
    }
    EXPECT_EQ(performed, 1) << "cue at " << cue_time;
  }
}

TEST_F(Retrieval, FirstWordsGestureIsUnderWayBeforeTheSpeech) {
  // The tiny database's thanks gesture strokes 0.56 s into its node (at least 0.37 s at the
  // fastest warp and anchor): a first word at 0.02 s needs the node begun before the speech.
  RetrievalInput input = speech(6.0);
  input.cues = {{text::SemanticKind::thanks, 0.02, 0, 1}};
  const RetrievalPlan plan = retrieve_motion(*db_, input);
  expect_valid(*db_, plan, 6.0);
  const PlannedNode& first = plan.nodes.front();
  EXPECT_LT(first.start_seconds, 0.0);
  EXPECT_EQ(first.cue, std::optional<std::size_t>(0));
  EXPECT_NEAR(stroke_seconds(*db_, first), 0.02, kSemanticStrokeTolerance);
  // Without the lead the plan starts with the speech and the word goes without its gesture.
  RetrievalOptions options;
  options.max_lead_seconds = 0.0;
  const RetrievalPlan late = retrieve_motion(*db_, input, options);
  expect_valid(*db_, late, 6.0, options);
  EXPECT_EQ(late.nodes.front().start_seconds, 0.0);
  for (const PlannedNode& p : late.nodes) EXPECT_FALSE(p.cue.has_value());
  options.max_lead_seconds = 3.0;
  EXPECT_THAT(test::error_of([&] { retrieve_motion(*db_, input, options); }),
              HasSubstr("max_lead_seconds"));
}

TEST_F(Retrieval, ANodeStrokesOnce) {
  // Two thanks cues 0.65-0.75 s apart: too close for two gestures (a node lasts at least 1.2 s),
  // too far for one stroke to be within the tolerance of both. A slot that holds both performs
  // one and misses the other (anchored on each cue in turn, both used to look performed).
  int spanned = 0;
  for (const double gap : {0.65, 0.7, 0.75})
    for (std::uint64_t seed = 0; seed < 8; ++seed) {
      RetrievalInput input = speech(6.0);
      input.cues = {{text::SemanticKind::thanks, 3.0, 0, 1}, {text::SemanticKind::thanks, 3.0 + gap, 4, 1}};
      RetrievalOptions options;
      options.seed = seed;
      options.lambda_r = 0.0;
      const RetrievalPlan plan = retrieve_motion(*db_, input, options);
      expect_valid(*db_, plan, 6.0, options);
      for (const PlannedNode& p : plan.nodes) {
        if (!(p.start_seconds <= 3.0 && 3.0 + gap < p.end_seconds)) continue;
        if (!db_->nodes[static_cast<std::size_t>(p.node)].kind) continue;
        ++spanned;
        EXPECT_GE(p.semantic_cost, kMissedCueCost) << "gap " << gap << ", seed " << seed;
        ASSERT_TRUE(p.cue.has_value());
        EXPECT_NEAR(stroke_seconds(*db_, p), input.cues[*p.cue].stroke_time, kSemanticStrokeTolerance);
      }
    }
  EXPECT_GT(spanned, 0);
}

TEST_F(Retrieval, APausePreparingAGestureIsNoPause) {
  // Silence from 2 to 4 s and a thanks at 4.3 s: the gesture's way to its stroke is meant
  // motion, so no pause of the plan (where synthesis calms the motion) overlaps it.
  RetrievalInput input = speech(8.0);
  std::fill(input.onset_envelope.begin() + 60, input.onset_envelope.begin() + 120, 0.0f);
  input.cues = {{text::SemanticKind::thanks, 4.3, 0, 1}};
  const RetrievalPlan plan = retrieve_motion(*db_, input);
  expect_valid(*db_, plan, 8.0);
  const auto gesture = std::find_if(plan.nodes.begin(), plan.nodes.end(),
                                    [](const PlannedNode& p) { return p.cue.has_value(); });
  ASSERT_NE(gesture, plan.nodes.end());
  ASSERT_LT(gesture->start_seconds, 4.0);  // it prepares in the silence
  const double stroke = stroke_seconds(*db_, *gesture);
  for (const Pause& pause : plan.pauses)
    EXPECT_TRUE(pause.end_seconds <= gesture->start_seconds + kTimeTolerance ||
                pause.start_seconds >= stroke - kTimeTolerance)
        << pause.start_seconds << "-" << pause.end_seconds << " s, gesture " << gesture->start_seconds
        << "-" << stroke << " s";
  // Without the cue the silence is one pause.
  input.cues.clear();
  EXPECT_EQ(retrieve_motion(*db_, input).pauses.size(), 1u);
}

TEST_F(Retrieval, MissingKindFallsBackToABeatGesture) {
  RetrievalInput input = speech(8.0);
  input.cues = {{text::SemanticKind::stop, 3.0, 0, 1}, {text::SemanticKind::thanks, 6.0, 4, 1}};
  RetrievalPlan plan;
  ASSERT_NO_THROW(plan = retrieve_motion(*db_, input));
  expect_valid(*db_, plan, 8.0);
  EXPECT_EQ(plan.fallback_cues, (std::vector<std::size_t>{0}));
  bool stop_cue_served = false, thanks_served = false;
  for (const PlannedNode& p : plan.nodes) {
    const auto& kind = db_->nodes[static_cast<std::size_t>(p.node)].kind;
    if (p.start_seconds <= 3.0 && 3.0 < p.end_seconds) {
      EXPECT_FALSE(kind.has_value());  // a beat node carries the stop cue
      stop_cue_served = p.cue == std::optional<std::size_t>(0);
    }
    if (kind) thanks_served = p.cue == std::optional<std::size_t>(1);
  }
  EXPECT_TRUE(stop_cue_served);
  EXPECT_TRUE(thanks_served);
  // Both slots, the beat's carrying the fallback cue and the gesture's, are judged by their
  // rhythm too (issue 18: a database without the words' gestures stood still through the
  // speech, any node placing a peak on the word costing nothing).
  for (const PlannedNode& p : plan.nodes) {
    if (p.cue) {
      EXPECT_GT(p.rhythm_cost, 0.0) << "cue " << *p.cue;
    }
  }
}

TEST_F(Retrieval, SameSeedSamePlanOtherSeedAnotherValidPlan) {
  const RetrievalInput input = speech(20.0);
  const auto signature = [](const RetrievalPlan& plan) {
    std::vector<std::pair<int, double>> s;
    for (const PlannedNode& p : plan.nodes) s.emplace_back(p.node, p.start_seconds);
    return s;
  };
  RetrievalOptions options;
  options.seed = 1;
  const RetrievalPlan first = retrieve_motion(*db_, input, options);
  const RetrievalPlan again = retrieve_motion(*db_, input, options);
  EXPECT_EQ(signature(first), signature(again));
  EXPECT_EQ(first.total_cost, again.total_cost);
  options.seed = 2;
  const RetrievalPlan other = retrieve_motion(*db_, input, options);
  expect_valid(*db_, other, 20.0, options);
  EXPECT_NE(signature(first), signature(other));
  // Temperature 0: the optimum, whatever the seed; it costs no more than a noisy plan.
  options.temperature = 0.0;
  const RetrievalPlan optimum = retrieve_motion(*db_, input, options);
  options.seed = 99;
  EXPECT_EQ(signature(optimum), signature(retrieve_motion(*db_, input, options)));
  constexpr double kFloatSumSlack = 1e-3;  // the search accumulates in float
  EXPECT_LE(optimum.total_cost, first.total_cost + kFloatSumSlack);
}

TEST_F(Retrieval, SpeechShorterThanAnyNodeGetsOneTrimmedNode) {
  const double seconds = 0.2;  // the shortest node is 0.5 s, 0.4 s at the fastest warp
  const RetrievalPlan plan = retrieve_motion(*db_, speech(seconds));
  expect_valid(*db_, plan, seconds);
  ASSERT_EQ(plan.nodes.size(), 1u);
  const PlannedNode& p = plan.nodes.front();
  EXPECT_LT(p.node_frames, db_->nodes[static_cast<std::size_t>(p.node)].frame_count());
  EXPECT_NEAR(p.node_frames / db_->frame_rate * p.warp, seconds - p.start_seconds, 1.0 / db_->frame_rate);
  // Even a single frame of speech.
  expect_valid(*db_, retrieve_motion(*db_, {0.01, {}, {}, {}}), 0.01);
}

TEST_F(Retrieval, SilenceGetsCalmMotion) {
  RetrievalInput input = speech(12.0);
  std::fill(input.onset_envelope.begin() + 120, input.onset_envelope.begin() + 240, 0.0f);
  const RetrievalPlan plan = retrieve_motion(*db_, input);
  expect_valid(*db_, plan, 12.0);
  double average = 0.0;
  for (const MotionNode& node : db_->nodes) average += node.mean_strength;
  average /= static_cast<double>(db_->nodes.size());
  constexpr double kIdleCostTolerance = 1e-6;
  int silent_slots = 0;
  for (const PlannedNode& p : plan.nodes)
    if (p.start_seconds >= 4.0 && p.end_seconds <= 8.0) {
      ++silent_slots;  // rhythm cost of a silent slot: strength above the calm floor
      EXPECT_NEAR(p.rhythm_cost,
                  silent_slot_cost(db_->nodes[static_cast<std::size_t>(p.node)].mean_strength,
                                   average, moving_strength(*db_)),
                  kIdleCostTolerance);
    }
  EXPECT_GE(silent_slots, 1);
}

TEST(RetrievalSilence, CalmMotionDoesForAPauseAsWellAsStanding) {
  // The silent-slot cost: nothing up to 0.3 of the moving strength, then linear in the strength
  // over 1.5 x the nodes' mean, capped at 1.
  EXPECT_DOUBLE_EQ(silent_slot_cost(0.0, 1.0, 2.0), 0.0);
  EXPECT_DOUBLE_EQ(silent_slot_cost(0.6, 1.0, 2.0), 0.0);
  EXPECT_NEAR(silent_slot_cost(1.35, 1.0, 2.0), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(silent_slot_cost(5.0, 1.0, 2.0), 1.0);
  EXPECT_DOUBLE_EQ(silent_slot_cost(1.0, 0.0, 2.0), 0.0);
  // The moving strength leaves out the frames at rest: a database half standing has the moving
  // strength of its other half.
  const fs::path dir = orate::test::temp_dir("body_retrieval_moving") / "takes";
  fs::create_directories(dir);
  motion::write_bvh(dir / "gestures.bvh", test::make_gesture_clip(8.0, 1.2));
  const MotionDatabase lively = build_motion_database(dir);
  motion::write_bvh(dir / "standing.bvh", test::make_gesture_clip(8.0, 0.0));
  const MotionDatabase half = build_motion_database(dir);
  EXPECT_GT(moving_strength(lively), 0.0);
  EXPECT_NEAR(moving_strength(half), moving_strength(lively), 0.05 * moving_strength(lively));
}

TEST_F(Retrieval, PlanListsThePausesOfTheSpeech) {
  // Syllable pulses (their troughs, 0.22 s, are shorter than a pause) with 4 s of silence.
  RetrievalInput input = speech(12.0);
  std::fill(input.onset_envelope.begin() + 120, input.onset_envelope.begin() + 240, 0.0f);
  const double frame = 1.0 / db_->frame_rate;
  const RetrievalPlan plan = retrieve_motion(*db_, input);
  ASSERT_EQ(plan.pauses.size(), 1u);
  // The pause starts in the trough before the silence (the pulse before frame 120 has faded).
  EXPECT_LE(plan.pauses[0].start_seconds, 4.0);
  EXPECT_GE(plan.pauses[0].start_seconds, 4.0 - 0.4);
  EXPECT_NEAR(plan.pauses[0].end_seconds, 8.0, frame);
  // Longer than any pause asked for: none; no envelope: none; a silent speech is one pause.
  RetrievalOptions options;
  options.min_pause_seconds = 5.0;
  EXPECT_TRUE(retrieve_motion(*db_, input, options).pauses.empty());
  EXPECT_TRUE(retrieve_motion(*db_, {12.0, {}, {}, {}}).pauses.empty());
  std::fill(input.onset_envelope.begin(), input.onset_envelope.end(), 0.0f);
  const RetrievalPlan silent = retrieve_motion(*db_, input);
  ASSERT_EQ(silent.pauses.size(), 1u);
  EXPECT_EQ(silent.pauses[0].start_seconds, 0.0);
  EXPECT_EQ(silent.pauses[0].end_seconds, 12.0);
}

// Strength peaks of a planned node's motion, in speech seconds (local maxima within +-3 frames).
std::vector<double> planned_peaks(const MotionDatabase& db, const PlannedNode& p) {
  std::vector<double> peaks;
  const auto curve = db.node_strength(p.node);
  const int frames = static_cast<int>(curve.size());
  for (int f = 3; f < frames - 3; ++f) {
    bool peak = true;
    for (int g = f - 3; g <= f + 3 && peak; ++g) peak = g == f || curve[static_cast<std::size_t>(g)] < curve[static_cast<std::size_t>(f)];
    if (peak) peaks.push_back(planned_time(db, p, f));
  }
  return peaks;
}

TEST_F(Retrieval, OnsetsDrawTheStrokes) {
  // Onsets at irregular times: with them the strokes (strength peaks) land nearer to an onset
  // than without them.
  const double seconds = 30.0;
  RetrievalInput input = speech(seconds);
  std::fill(input.onset_envelope.begin(), input.onset_envelope.end(), 1.0f);
  for (double t = 0.3; t < seconds; t += 0.45 + 0.35 * std::sin(t * 1.7)) input.onsets.push_back(t);
  const auto mean_distance = [&](const RetrievalPlan& plan) {
    double sum = 0.0;
    int count = 0;
    for (const PlannedNode& p : plan.nodes)
      for (double peak : planned_peaks(*db_, p)) {
        double best = 1e9;
        for (double onset : input.onsets) best = std::min(best, std::abs(onset - peak));
        sum += best;
        ++count;
      }
    return count ? sum / count : 1e9;
  };
  RetrievalOptions without;
  without.beat_weight = 0.0;
  const double aligned = mean_distance(retrieve_motion(*db_, input));
  const double unaligned = mean_distance(retrieve_motion(*db_, input, without));
  std::printf("mean stroke-to-onset distance: %.3f s with onsets, %.3f s without\n", aligned,
              unaligned);
  EXPECT_LT(aligned, 0.8 * unaligned);
  const RetrievalPlan plan = retrieve_motion(*db_, input);
  expect_valid(*db_, plan, seconds);
  // Anchored strokes move at most max_stroke_shift_seconds, and the time map stays monotonic
  // and inside the slot.
  int anchored = 0;
  for (const PlannedNode& p : plan.nodes) {
    const MotionNode& node = db_->nodes[static_cast<std::size_t>(p.node)];
    if (!p.stroke_seconds) continue;
    ++anchored;
    const double uniform = p.start_seconds + node.stroke_frame * p.warp / db_->frame_rate;
    EXPECT_LE(std::abs(*p.stroke_seconds - uniform), RetrievalOptions{}.max_stroke_shift_seconds + 1e-9);
    double previous = p.start_seconds - 1e-12;
    for (int f = 0; f < p.node_frames; ++f) {
      const double t = planned_time(*db_, p, f);
      EXPECT_GT(t, previous);
      EXPECT_NEAR(node_time_at(*db_, p, t), f / db_->frame_rate, 1e-9);
      previous = t;
    }
  }
  EXPECT_GT(anchored, 0);

  RetrievalInput outside = input;
  outside.onsets.push_back(seconds + 1.0);
  EXPECT_THAT(test::error_of([&] { retrieve_motion(*db_, outside); }),
              HasSubstr("outside the speech"));
  RetrievalOptions bad;
  bad.beat_weight = 2.0;
  EXPECT_THAT(test::error_of([&] { retrieve_motion(*db_, input, bad); }), HasSubstr("beat_weight"));
  bad = {};
  bad.max_stroke_shift_seconds = 1.0;
  EXPECT_THAT(test::error_of([&] { retrieve_motion(*db_, input, bad); }),
              HasSubstr("max_stroke_shift_seconds"));
  bad = {};
  bad.level_weight = -1.0;
  EXPECT_THAT(test::error_of([&] { retrieve_motion(*db_, input, bad); }), HasSubstr("level_weight"));
}

TEST(RetrievalStillness, SpeechGetsMotionNotAStandingPose) {
  // Half the database stands (a long take of the arms at rest, the hips swaying), as the built-in
  // library's rests and idle poses do: through speech, quiet stretches too, the search plays the
  // gestures.
  const fs::path dir = orate::test::temp_dir("body_retrieval_stillness") / "takes";
  fs::create_directories(dir);
  motion::write_bvh(dir / "gestures.bvh", test::make_gesture_clip(8.0, 1.2));
  motion::write_bvh(dir / "standing.bvh", test::make_gesture_clip(10.0, 0.0));
  // A fixed edge threshold, as the built-in library's (the standing take's joins cost nothing, so
  // the 10th percentile of the costs would be 0).
  BuildOptions options;
  options.graph.sigma = 0.03;
  const MotionDatabase db = build_motion_database(dir, options);
  RetrievalInput input;
  input.duration_seconds = 10.0;
  // Loud and quiet stretches of 2 s: the quiet ones' level alone would ask for the standing take.
  for (int f = 0; f < static_cast<int>(std::lround(input.duration_seconds * db.frame_rate)); ++f)
    input.onset_envelope.push_back(f / db.frame_rate - 4.0 * std::floor(f / db.frame_rate / 4.0) < 2.0 ? 1.0f : 0.15f);
  const auto standing_seconds = [&](const RetrievalPlan& plan) {
    double seconds = 0.0;
    for (const PlannedNode& p : plan.nodes) {
      const MotionNode& node = db.nodes[static_cast<std::size_t>(p.node)];
      if (db.takes[static_cast<std::size_t>(node.take)].source == "standing.bvh")
        seconds += p.end_seconds - p.start_seconds;
    }
    return seconds;
  };
  const RetrievalPlan plan = retrieve_motion(db, input);
  expect_valid(db, plan, input.duration_seconds);
  RetrievalOptions without;
  without.still_weight = 0.0;
  const double unchecked = standing_seconds(retrieve_motion(db, input, without));
  std::printf("standing through 10 s of speech: %.2f s, %.2f s without the stillness term\n",
              standing_seconds(plan), unchecked);
  EXPECT_LE(standing_seconds(plan), 1.0);
  EXPECT_GT(unchecked, 2.0);  // the quiet stretches do ask for it without the term
  RetrievalOptions bad;
  bad.still_weight = 1.5;
  EXPECT_THAT(test::error_of([&] { retrieve_motion(db, input, bad); }), HasSubstr("still_weight"));
}

TEST(RetrievalVariety, GestureVariantIsTheTakeWithoutItsNumber) {
  EXPECT_EQ(gesture_variant("you_point_2.bvh"), "you_point");
  EXPECT_EQ(gesture_variant("sub/you_point_brisk_1.bvh"), "you_point");
  EXPECT_EQ(gesture_variant("dataset-1_bow_active_001.bvh"), "dataset-1_bow_active");
  EXPECT_EQ(gesture_variant("067_Speech_2_x_1_0.bvh"), "067_Speech_2_x_1");
  EXPECT_EQ(gesture_variant("take.bvh"), "take");
  EXPECT_EQ(gesture_variant("_7.bvh"), "_7");
  EXPECT_EQ(gesture_variant("12"), "12");
}

TEST(RetrievalVariety, AKindRepeatedSoonTakesAnotherGesture) {
  // Two gestures of one kind (a wave and a bow, two takes of each; the bow's swing starts
  // mid-way) and beats; the kind asked for every 2.5 s: each performance of it differs from the
  // one before, where without the repeat cost the search's favourite does for all.
  const fs::path dir = orate::test::temp_dir("body_retrieval_variety") / "takes";
  fs::create_directories(dir);
  const std::string segment =
      R"({"format": "orate-motion-annotation", "version": 1,
          "segments": [{"kind": "thanks", "start": 0.4, "end": 2.0, "stroke": 1.2}]})";
  for (const char* take : {"wave_1", "wave_2", "bow_1", "bow_2"}) {
    const bool wave = std::string(take).starts_with("wave");
    motion::write_bvh(dir / (std::string(take) + ".bvh"),
                      test::make_gesture_clip(2.4, wave ? 1.0 : 1.4, wave ? 0.0 : 0.6));
    test::write_text(dir / (std::string(take) + ".json"), segment);
  }
  motion::write_bvh(dir / "beats.bvh", test::make_gesture_clip(10.0, 1.2));
  BuildOptions build;
  build.graph.sigma = 0.03;
  build.graph.connect_components = true;
  const MotionDatabase db = build_motion_database(dir, build);
  RetrievalInput input;
  input.duration_seconds = 12.0;
  input.onset_envelope = test::pulse_envelope(input.duration_seconds, db.frame_rate, 2.5);
  for (double t = 1.5; t < 11.0; t += 2.5) input.cues.push_back({text::SemanticKind::thanks, t});
  const auto performed = [&](const RetrievalOptions& options) {
    std::vector<std::string> variants;
    for (const PlannedNode& p : retrieve_motion(db, input, options).nodes)
      if (p.cue) variants.push_back(gesture_variant(db.takes[static_cast<std::size_t>(db.nodes[static_cast<std::size_t>(p.node)].take)].source));
    return variants;
  };
  int repeated = 0;
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    RetrievalOptions options;
    options.seed = seed;
    const std::vector<std::string> varied = performed(options);
    options.repeat_seconds = 0.0;
    const std::vector<std::string> plain = performed(options);
    std::string line, without;
    for (const auto& v : varied) line += " " + v;
    for (const auto& v : plain) without += " " + v;
    std::printf("seed %llu:%s (without the repeat cost:%s)\n", static_cast<unsigned long long>(seed),
                line.c_str(), without.c_str());
    ASSERT_EQ(varied.size(), input.cues.size());
    for (std::size_t i = 1; i < varied.size(); ++i) EXPECT_NE(varied[i], varied[i - 1]) << seed;
    repeated += std::adjacent_find(plain.begin(), plain.end()) != plain.end();
  }
  EXPECT_GT(repeated, 0);  // the case asks for the cost: without it a gesture repeats
  RetrievalOptions bad;
  bad.repeat_seconds = -1.0;
  EXPECT_THAT(test::error_of([&] { retrieve_motion(db, input, bad); }), HasSubstr("repeat_seconds"));
}

TEST_F(Retrieval, BadInputsAreClearErrors) {
  EXPECT_THAT(test::error_of([] { retrieve_motion(MotionDatabase{}, {5.0, {}, {}, {}}); }),
              HasSubstr("the motion database has no nodes"));
  EXPECT_THAT(test::error_of([] { retrieve_motion(*db_, {0.0, {}, {}, {}}); }),
              HasSubstr("speech duration 0 s is not positive"));
  EXPECT_THAT(test::error_of([] { retrieve_motion(*db_, {-1.0, {}, {}, {}}); }), HasSubstr("not positive"));
  EXPECT_THAT(test::error_of([] {
                RetrievalInput input = speech(5.0);
                input.onset_envelope.resize(100);
                retrieve_motion(*db_, input);
              }),
              HasSubstr("onset envelope has 100 frames, the speech 150"));
  EXPECT_THAT(test::error_of([] {
                RetrievalInput input = speech(5.0);
                input.onset_envelope[3] = -1.0f;
                retrieve_motion(*db_, input);
              }),
              HasSubstr("at frame 3 is negative or not finite"));
  EXPECT_THAT(test::error_of([] {
                RetrievalInput input = speech(5.0);
                input.cues = {{text::SemanticKind::thanks, 6.0, 0, 1}};
                retrieve_motion(*db_, input);
              }),
              HasSubstr("cue 0 (thanks) has stroke time 6 s outside the speech"));
  EXPECT_THAT(test::error_of([] {
                RetrievalOptions options;
                options.max_warp = 3.0;
                retrieve_motion(*db_, speech(5.0), options);
              }),
              HasSubstr("option max_warp = 3 is outside [1, 2]"));
  EXPECT_THAT(test::error_of([] {
                RetrievalOptions options;
                options.min_pause_seconds = -1.0;
                retrieve_motion(*db_, speech(5.0), options);
              }),
              HasSubstr("min_pause_seconds"));
  // An envelope one frame off (rounding) is accepted.
  RetrievalInput input = speech(5.0);
  input.onset_envelope.push_back(0.5f);
  expect_valid(*db_, retrieve_motion(*db_, input), 5.0);
}

}  // namespace
}  // namespace orate::body
