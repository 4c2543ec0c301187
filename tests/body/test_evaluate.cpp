// The body evaluation metrics on synthetic clips with known answers, and the human reference
// figures of the ZEGGS take against its own speech (skipped without the shared data).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <algorithm>
#include <vector>

#include "body_test_support.hpp"
#include "orate/audio/audio.hpp"
#include "orate/audio/features.hpp"
#include "orate/body/evaluate.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/analysis.hpp"
#include "orate/motion/bvh.hpp"
#include "orate/motion/clip.hpp"
#include "orate/motion/retarget.hpp"
#include "test_data.hpp"

namespace orate::body {
namespace {

using motion::Bone;
using motion::Clip;
using motion::Vec3;
using test::error_of;
using ::testing::HasSubstr;

constexpr double kFps = 30.0;
// Strokes placed exactly on the onsets land within half a frame of them after sampling.
constexpr double kAlignedScore = 0.9;
constexpr double kAlignedZ = 3.0;
// A score this far below chance-free alignment once the strokes miss the onsets by 0.5 s.
constexpr double kMisalignedScore = 0.1;
// Strokes unrelated to the onsets: z within this of 0.
constexpr double kChanceZ = 2.0;
constexpr double kLagTolerance = 1.0 / kFps + 1e-9;
constexpr double kSpeedToleranceCmPerS = 1e-6;
// A smooth clip's joins are no rougher than its 99th-percentile jerk, give or take.
constexpr double kSmoothRoughness = 1.5;
// A 5 cm jump of the whole body at a join dwarfs every jerk of the gesturing.
constexpr double kJumpRoughness = 10.0;
// The ZEGGS take's strokes against its own speech: the lowest z-score worth asserting (4.25 with
// the default options; 4.35 before the stroke floor).
constexpr double kHumanStrokeZ = 2.0;

std::size_t u(int i) {
  return static_cast<std::size_t>(i);
}

// Onsets with irregular gaps in [min_gap, min_gap + spread) seconds (golden-ratio sequence),
// from 1 s to `seconds` - 1 s.
std::vector<double> irregular_times(double seconds, double min_gap, double spread, double phase) {
  std::vector<double> times;
  double t = 1.0;
  for (int i = 0; t < seconds - 1.0; ++i) {
    times.push_back(t);
    t += min_gap + spread * std::fmod(phase + i * std::numbers::phi, 1.0);
  }
  return times;
}

// A standing figure (metres, Y up) whose forearms swing so that the hands' speed is a Gaussian
// bump of width 0.06 s at each stroke time (alternating directions, so the swing stays bounded and
// the speed falls to zero between strokes).
Clip clip_with_strokes(const std::vector<double>& strokes, double seconds) {
  Clip clip;
  clip.skeleton = motion::test::make_mixamo_skeleton();
  clip.frame_rate = kFps;
  const motion::BoneMap bones = motion::map_bones(clip.skeleton);
  const int left = bones.require(Bone::left_lower_arm),
            right = bones.require(Bone::right_lower_arm);
  constexpr double kWidth = 0.06, kSwingDegrees = 40.0;
  const auto frames = static_cast<int>(std::lround(seconds * kFps));
  for (int f = 0; f < frames; ++f) {
    const double t = f / kFps;
    double angle = 0.0;
    for (std::size_t i = 0; i < strokes.size(); ++i) {
      const double step = 0.5 * (1.0 + std::erf((t - strokes[i]) / (std::numbers::sqrt2 * kWidth)));
      angle += (i % 2 == 0 ? 1.0 : -1.0) * kSwingDegrees * step;
    }
    motion::Pose pose = clip.skeleton.rest_pose();
    pose.rotations[u(left)] =
        motion::quat_from_euler_degrees({angle, 0.0, 0.0}, motion::EulerOrder{});
    pose.rotations[u(right)] =
        motion::quat_from_euler_degrees({-angle, 0.0, 0.0}, motion::EulerOrder{});
    clip.frames.push_back(pose);
  }
  return clip;
}

// Speech with the given onsets; its envelope a bump at each onset, `delay` seconds late.
SpeechRhythm speech_with_onsets(const std::vector<double>& onsets, double seconds,
                                double delay = 0.0) {
  SpeechRhythm speech;
  speech.onsets = onsets;
  speech.duration = seconds;
  speech.envelope_rate = 100.0;
  const auto frames = static_cast<int>(std::lround(seconds * speech.envelope_rate));
  for (int i = 0; i < frames; ++i) {
    const double t = i / speech.envelope_rate;
    double value = 0.0;
    for (double onset : onsets) value += std::exp(-std::pow((t - onset - delay) / 0.08, 2.0));
    speech.envelope.push_back(static_cast<float>(value));
  }
  return speech;
}

class Rhythm : public ::testing::Test {
 protected:
  static constexpr double kSeconds = 40.0;
  std::vector<double> onsets = irregular_times(kSeconds, 1.0, 0.6, 0.3);
  SpeechRhythm speech = speech_with_onsets(onsets, kSeconds);
};

TEST_F(Rhythm, StrokesOnOnsetsAlignAndBeatChance) {
  const Clip clip = clip_with_strokes(onsets, kSeconds);
  const RhythmScores scores = rhythm_alignment(clip, motion::map_bones(clip.skeleton), speech);
  EXPECT_EQ(scores.motion_beats, static_cast<int>(onsets.size()));
  EXPECT_EQ(scores.speech_onsets, static_cast<int>(onsets.size()));
  EXPECT_GT(scores.maxima.score, kAlignedScore);
  EXPECT_GT(scores.maxima.score_over_onsets, kAlignedScore);
  EXPECT_GT(scores.maxima.z_score, kAlignedZ);
  EXPECT_LT(scores.minima.score, kMisalignedScore);  // halfway between strokes
  EXPECT_LT(scores.minima.z_score, scores.maxima.z_score);
  EXPECT_GT(scores.maxima.shifts, 300);
  EXPECT_GT(scores.envelope_correlation, 0.8);
  EXPECT_NEAR(scores.best_lag_seconds, 0.0, kLagTolerance);
}

TEST_F(Rhythm, StrokesHalfASecondLateMissTheOnsets) {
  std::vector<double> late = onsets;
  for (double& t : late) t += 0.5;
  const Clip clip = clip_with_strokes(late, kSeconds);
  const RhythmScores scores = rhythm_alignment(clip, motion::map_bones(clip.skeleton), speech);
  EXPECT_LT(scores.maxima.score, kMisalignedScore);
  EXPECT_LT(scores.maxima.z_score, 0.0);
}

TEST_F(Rhythm, UnrelatedStrokesScoreAtChance) {
  const Clip clip = clip_with_strokes(irregular_times(kSeconds, 0.7, 1.1, 0.77), kSeconds);
  const RhythmScores scores = rhythm_alignment(clip, motion::map_bones(clip.skeleton), speech);
  EXPECT_NEAR(scores.maxima.z_score, 0.0, kChanceZ);
  EXPECT_NEAR(scores.maxima.score, scores.maxima.shifted_mean, 3.0 * scores.maxima.shifted_std);
}

TEST_F(Rhythm, EnvelopeLagIsFoundWithItsSign) {
  const Clip clip = clip_with_strokes(onsets, kSeconds);
  // The speech's energy comes 0.2 s after the strokes: the motion leads, a negative lag.
  const RhythmScores scores = rhythm_alignment(clip, motion::map_bones(clip.skeleton),
                                               speech_with_onsets(onsets, kSeconds, 0.2));
  EXPECT_NEAR(scores.best_lag_seconds, -0.2, kLagTolerance);
  EXPECT_GT(scores.envelope_correlation, 0.8);
  EXPECT_LT(scores.envelope_correlation_at_zero, scores.envelope_correlation);
}

TEST_F(Rhythm, HandsStillWhileSpeakingAreFound) {
  // Speech from 1 s to 39 s without a pause (its energy level throughout), strokes on every onset:
  // the hands keep moving while it goes on.
  SpeechRhythm talk = speech;
  for (std::size_t i = 0; i < talk.envelope.size(); ++i) {
    const double t = static_cast<double>(i) / talk.envelope_rate;
    talk.envelope[i] = t > 1.0 && t < kSeconds - 1.0 ? 1.0f : 0.0f;
  }
  const Clip moving = clip_with_strokes(onsets, kSeconds);
  const motion::BoneMap bones = motion::map_bones(moving.skeleton);
  const StillWhileSpeaking busy = still_while_speaking(moving, bones, talk);
  EXPECT_NEAR(busy.speaking_seconds, kSeconds - 2.0 + 0.5, 0.1);
  EXPECT_LT(busy.longest_seconds, 2.0);
  EXPECT_EQ(busy.frozen_stretches, 0);
  // No strokes between 10 s and 20 s while the speech goes on: one frozen stretch there.
  std::vector<double> gap;
  for (double t : onsets)
    if (t < 10.0 || t > 20.0) gap.push_back(t);
  const StillWhileSpeaking frozen = still_while_speaking(clip_with_strokes(gap, kSeconds), bones, talk);
  EXPECT_GT(frozen.longest_seconds, 8.0);
  EXPECT_NEAR(frozen.longest_start, 10.0, 1.0);
  EXPECT_GE(frozen.frozen_stretches, 1);
  EXPECT_GT(frozen.still_fraction, busy.still_fraction);
}

TEST(BeatAlignmentScore, IsTheMeanGaussianOfTheNearestDistance) {
  const std::vector<double> beats = {1.0, 2.1, 5.0};
  const std::vector<double> targets = {2.0, 1.0, 4.7};  // any order
  const double sigma = 0.1;
  const double expected =
      (1.0 + std::exp(-0.01 / (2 * sigma * sigma)) + std::exp(-0.09 / (2 * sigma * sigma))) / 3.0;
  EXPECT_NEAR(beat_alignment_score(beats, targets, sigma), expected, 1e-12);
  EXPECT_EQ(beat_alignment_score({}, targets, sigma), 0.0);
  EXPECT_THAT(error_of([&] { beat_alignment_score(beats, {}, sigma); }), HasSubstr("no target"));
}

TEST(FindBeats, NeedsProminence) {
  // Two real peaks (frames 15 and 60), and in the trough between them (frame 37) a bump of 0.15:
  // a local maximum of prominence 0.13, under 0.3 x the curve's standard deviation (0.7).
  std::vector<double> curve;
  for (int f = 0; f < 90; ++f) curve.push_back(std::sin(f / 90.0 * 4.0 * std::numbers::pi - 0.5));
  curve[37] += 0.15;
  const std::vector<int> maxima = find_beats(curve, kFps, false);
  EXPECT_THAT(maxima, ::testing::ElementsAre(15, 60));
  BodyEvalOptions loose;
  loose.min_prominence = 0.0;
  EXPECT_THAT(find_beats(curve, kFps, false, loose), ::testing::ElementsAre(15, 37, 60));
  EXPECT_TRUE(find_beats(std::vector<double>(30, 1.0), kFps, false).empty());  // a plateau
}

// A figure with lowered arms (turned 75 degrees down about Z): still for `still_before` s, then its right forearm swings 60 degrees
// back and forth once a second, then still again for `still_after` s.
Clip clip_with_rests(double still_before, double moving, double still_after, double fps = kFps) {
  Clip clip;
  clip.skeleton = motion::test::make_mixamo_skeleton();
  clip.frame_rate = fps;
  const motion::BoneMap bones = motion::map_bones(clip.skeleton);
  const int left = bones.require(Bone::left_upper_arm), right = bones.require(Bone::right_upper_arm);
  const int forearm = bones.require(Bone::right_lower_arm);
  const auto frames = static_cast<int>(std::lround((still_before + moving + still_after) * fps));
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps - still_before;
    motion::Pose pose = clip.skeleton.rest_pose();
    pose.rotations[u(left)] = motion::quat_from_euler_degrees({-75.0, 0.0, 0.0}, motion::EulerOrder{});
    pose.rotations[u(right)] = motion::quat_from_euler_degrees({75.0, 0.0, 0.0}, motion::EulerOrder{});
    const double swing = t > 0.0 && t < moving ? 30.0 * (1.0 - std::cos(2.0 * std::numbers::pi * t)) : 0.0;
    // Euler order z, x, y: the last angle turns about the forearm's Y, bending it forward.
    pose.rotations[u(forearm)] = motion::quat_from_euler_degrees({0.0, 0.0, -swing}, motion::EulerOrder{});
    clip.frames.push_back(pose);
  }
  return clip;
}

TEST(AngularMotion, TurnsInDegreesPerFrameAt30Fps) {
  // The forearm turns 30 (1 - cos 2 pi t) degrees: peak rate 60 pi deg/s = 6.28 deg per 30 fps
  // frame; its acceleration peaks at 120 pi^2 deg/s^2 = 1.32 deg per frame^2 (sampled: 1.31).
  for (double fps : {30.0, 60.0}) {
    const Clip clip = clip_with_rests(0.5, 2.0, 0.5, fps);
    const AngularMotion turning = angular_motion(clip, motion::map_bones(clip.skeleton));
    ASSERT_EQ(turning.groups.size(), 4u);
    EXPECT_EQ(turning.groups[2].group, "forearm");
    EXPECT_NEAR(turning.groups[2].max_speed, 6.27, 0.02) << fps;
    EXPECT_EQ(turning.groups[2].max_speed_joint, "RightForeArm");
    EXPECT_NEAR(turning.groups[2].max_acceleration, 1.31, 0.02) << fps;
    // The hand rides on the forearm: relative to the hips it turns as much.
    EXPECT_NEAR(turning.groups[3].max_speed, turning.groups[2].max_speed, 1e-6);
    EXPECT_LT(turning.groups[1].max_speed, 1e-9);  // the upper arms hold still
  }
}

TEST(AngularMotion, ASnapIsItsAngleInOneFrame) {
  Clip clip = clip_with_rests(1.0, 0.0, 1.0);
  const int hand = motion::map_bones(clip.skeleton).require(Bone::right_hand);
  for (int f = 15; f < clip.frame_count(); ++f)
    clip.frames[u(f)].rotations[u(hand)] =
        motion::quat_from_euler_degrees({54.0, 0.0, 0.0}, motion::EulerOrder{});
  const AngularMotion turning = angular_motion(clip, motion::map_bones(clip.skeleton));
  EXPECT_NEAR(turning.groups[3].max_speed, 54.0, 1e-6);
  EXPECT_NEAR(turning.groups[3].max_speed_time, 0.5, 1e-9);
  // Its angular velocity jumps from 0 to 54 and back to 0.
  EXPECT_NEAR(turning.groups[3].max_acceleration, 54.0, 1e-6);
  EXPECT_NEAR(turning.max_speed, 54.0, 1e-6);
}

TEST(RestAtEnds, StillLowHandsAtBothEnds) {
  const Clip clip = clip_with_rests(0.5, 2.0, 0.3);
  const motion::BoneMap bones = motion::map_bones(clip.skeleton);
  const RestAtEnds rest = rest_at_ends(clip, bones);
  EXPECT_TRUE(rest.starts_at_rest);
  EXPECT_TRUE(rest.ends_at_rest);
  EXPECT_NEAR(rest.start_still_seconds, 0.5, 1.5 / kFps);
  EXPECT_NEAR(rest.end_still_seconds, 0.3, 1.5 / kFps);
  EXPECT_LT(rest.start_hand_height, 0.0);  // lowered arms: the wrists below the hips

  const Clip moving = clip_with_rests(0.0, 2.5, 0.0);
  const RestAtEnds busy = rest_at_ends(moving, bones);
  EXPECT_FALSE(busy.starts_at_rest);
  EXPECT_LT(busy.start_still_seconds, 0.1);
  // T-pose hands still, but at shoulder height: not at rest.
  Clip raised = clip_with_rests(1.0, 0.0, 0.0);
  for (auto& pose : raised.frames) pose = raised.skeleton.rest_pose();
  const RestAtEnds high = rest_at_ends(raised, bones);
  EXPECT_GT(high.start_hand_height, 0.5);
  EXPECT_FALSE(high.starts_at_rest);
}

TEST(SemanticCoverage, CountsTagsWithAGestureOfTheirKindNearby) {
  using text::SemanticKind;
  const std::vector<SemanticCue> tags = {
      {SemanticKind::thanks, 1.0}, {SemanticKind::you, 2.0}, {SemanticKind::yes, 3.0}};
  const std::vector<PerformedGesture> gestures = {
      {SemanticKind::thanks, 1.25}, {SemanticKind::you, 2.5}, {SemanticKind::no, 3.0}};
  const SemanticCoverage coverage = semantic_coverage(tags, gestures);
  EXPECT_EQ(coverage.tags, 3);
  EXPECT_EQ(coverage.covered, 1);
  EXPECT_DOUBLE_EQ(coverage.fraction, 1.0 / 3.0);
  EXPECT_THAT(coverage.tag_covered, ::testing::ElementsAre(true, false, false));
  EXPECT_DOUBLE_EQ(semantic_coverage({}, gestures).fraction, 1.0);
}

TEST(SemanticCoverage, PlanGivesStrokesInOutputTime) {
  MotionDatabase db;
  db.frame_rate = kFps;
  MotionNode thanks;
  thanks.kind = text::SemanticKind::thanks;
  thanks.stroke_frame = 15;
  MotionNode beat;
  db.nodes = {thanks, beat};
  RetrievalPlan plan;
  const auto slot = [](int node, double start, double end, double warp, int frames) {
    PlannedNode p;
    p.node = node;
    p.start_seconds = start;
    p.end_seconds = end;
    p.warp = warp;
    p.node_frames = frames;
    return p;
  };
  plan.nodes = {slot(1, 0.0, 1.0, 1.0, 30), slot(0, 1.0, 2.2, 1.2, 30), slot(0, 2.2, 2.4, 1.0, 6)};
  const std::vector<PerformedGesture> gestures = performed_gestures(db, plan);
  ASSERT_EQ(gestures.size(), 1u);  // the trimmed last node never reaches its stroke
  EXPECT_EQ(gestures[0].kind, text::SemanticKind::thanks);
  EXPECT_NEAR(gestures[0].stroke_time, 1.0 + 0.5 * 1.2, 1e-12);
  // Node 1 then node 0 twice: both are joins. Had node 0 followed its take's previous node
  // where it stopped, there would be no join.
  EXPECT_THAT(join_times(db, plan), ::testing::ElementsAre(1.0, 2.2));
  db.nodes[1].end_frame = 30;
  db.nodes[0].first_frame = 30;
  db.nodes[0].end_frame = 60;
  EXPECT_THAT(join_times(db, plan), ::testing::ElementsAre(2.2));
  // Where a pause ends inside the speech the calmed motion resumes: a transition too.
  plan.duration_seconds = 2.4;
  plan.pauses = {{0.2, 0.7}, {2.0, 2.4}};
  EXPECT_THAT(join_times(db, plan), ::testing::ElementsAre(0.7, 2.2));
}

TEST(TransitionRoughness, SmoothClipWithFakeJoinsIsNotRough) {
  const Clip clip = test::make_gesture_clip(8.0, 1.0);
  const std::vector<double> joins = {1.7, 3.3, 5.1, 6.4};
  const RoughnessScores rough = transition_roughness(clip, motion::map_bones(clip.skeleton), joins);
  EXPECT_EQ(rough.joins, 4);
  EXPECT_EQ(rough.join_ratios.size(), 4u);
  EXPECT_GT(rough.roughness, 0.0);
  EXPECT_LT(rough.roughness, kSmoothRoughness);
  EXPECT_LE(rough.mean_join_ratio, rough.roughness);
}

TEST(TransitionRoughness, DiscontinuityAtAJoinIsRough) {
  Clip clip = test::make_gesture_clip(8.0, 1.0);
  const motion::BoneMap bones = motion::map_bones(clip.skeleton);
  const int join_frame = 99;  // at 3.3 s
  for (int f = join_frame; f < clip.frame_count(); ++f)
    clip.frames[u(f)].translations[0].x() += 0.05;
  const std::vector<double> joins = {1.7, join_frame / kFps, 5.1};
  const RoughnessScores rough = transition_roughness(clip, bones, joins);
  EXPECT_GT(rough.roughness, kJumpRoughness);
  EXPECT_GT(rough.join_ratios[1], kJumpRoughness);
  EXPECT_LT(rough.join_ratios[0], kSmoothRoughness);
  EXPECT_EQ(transition_roughness(clip, bones, {}).joins, 0);
}

// The standing figure (feet 6 cm above the origin) for `seconds`, its root moving along +X at
// `speed` metres per second.
Clip standing_clip(double seconds, double speed) {
  Clip clip;
  clip.skeleton = motion::test::make_mixamo_skeleton();
  clip.frame_rate = kFps;
  for (int f = 0; f < static_cast<int>(std::lround(seconds * kFps)); ++f) {
    motion::Pose pose = clip.skeleton.rest_pose();
    pose.translations[0].x() += speed * f / kFps;
    clip.frames.push_back(pose);
  }
  return clip;
}

TEST(FootSkating, PlantedFeetDoNotSkate) {
  const Clip clip = standing_clip(2.0, 0.0);
  const FootSkating skating = foot_skating(clip, motion::map_bones(clip.skeleton));
  EXPECT_NEAR(skating.mean_speed_cm_per_s, 0.0, kSpeedToleranceCmPerS);
  EXPECT_DOUBLE_EQ(skating.contact_fraction, 1.0);
  EXPECT_EQ(skating.contact_frames, 2 * 59);
  EXPECT_NEAR(skating.floor_height_cm, 6.0, 1e-9);
}

TEST(FootSkating, SlidingFeetSkateAtTheirSpeed) {
  const Clip clip = standing_clip(2.0, 0.4);
  const motion::BoneMap bones = motion::map_bones(clip.skeleton);
  FootSkating skating = foot_skating(clip, bones);
  EXPECT_NEAR(skating.mean_speed_cm_per_s, 40.0, kSpeedToleranceCmPerS);
  EXPECT_NEAR(skating.p95_speed_cm_per_s, 40.0, kSpeedToleranceCmPerS);
  // The same clip in centimetres, the unit given explicitly.
  BodyEvalOptions options;
  options.units_per_metre = 100.0;
  skating = foot_skating(motion::change_length_unit(clip, 100.0), bones, options);
  EXPECT_NEAR(skating.mean_speed_cm_per_s, 40.0, kSpeedToleranceCmPerS);
}

TEST(FootSkating, LiftedFootIsNotInContact) {
  Clip clip = standing_clip(2.0, 0.4);
  const motion::BoneMap bones = motion::map_bones(clip.skeleton);
  // The right leg raised by bending at the hip, so the right foot is far above the floor.
  for (motion::Pose& pose : clip.frames)
    pose.rotations[u(bones.require(Bone::right_upper_leg))] =
        motion::quat_from_euler_degrees({0.0, -60.0, 0.0}, motion::EulerOrder{});
  const FootSkating skating = foot_skating(clip, bones);
  EXPECT_DOUBLE_EQ(skating.contact_fraction, 0.5);
  EXPECT_NEAR(skating.mean_speed_cm_per_s, 40.0, kSpeedToleranceCmPerS);
}

TEST(Diversity, IdenticalClipsAreZeroAndPlacementDoesNotCount) {
  const Clip a = test::make_gesture_clip(3.0, 1.0);
  const motion::BoneMap bones = motion::map_bones(a.skeleton);
  EXPECT_DOUBLE_EQ(diversity(a, a, bones).mean_distance_cm, 0.0);
  Clip moved = a;
  const motion::Quat turn = motion::quat_from_euler_degrees({0.0, 0.0, 90.0}, motion::EulerOrder{});
  for (motion::Pose& pose : moved.frames) {
    pose.translations[0] = turn * pose.translations[0] + Vec3(2.0, 0.0, -1.0);
    pose.rotations[0] = turn * pose.rotations[0];
  }
  EXPECT_NEAR(diversity(a, moved, bones).mean_distance_cm, 0.0, 1e-6);
  const DiversityScores apart = diversity(a, test::make_gesture_clip(3.0, 1.7, 1.0), bones);
  EXPECT_GT(apart.mean_distance_cm, 1.0);
  EXPECT_NEAR(apart.mean_distance_leg_lengths,
              apart.mean_distance_cm / 100.0 / motion::leg_length(a.skeleton, bones), 1e-9);
}

TEST(GuessUnits, FromTheLegLength) {
  const motion::Skeleton skeleton = motion::test::make_mixamo_skeleton();
  const motion::BoneMap bones = motion::map_bones(skeleton);
  EXPECT_EQ(guess_units_per_metre(skeleton, bones), 1.0);
  const Clip clip = standing_clip(0.1, 0.0);
  EXPECT_EQ(guess_units_per_metre(motion::change_length_unit(clip, 100.0).skeleton, bones), 100.0);
  EXPECT_THAT(error_of([&] {
                guess_units_per_metre(motion::change_length_unit(clip, 10.0).skeleton, bones);
              }),
              HasSubstr("give the length unit explicitly"));
}

TEST(BodyEvalErrors, NameWhatIsWrong) {
  const std::vector<double> onsets = irregular_times(10.0, 1.0, 0.6, 0.3);
  const Clip clip = clip_with_strokes(onsets, 10.0);
  const motion::BoneMap bones = motion::map_bones(clip.skeleton);
  const SpeechRhythm speech = speech_with_onsets(onsets, 10.0);
  Clip empty = clip;
  empty.frames.clear();
  Clip nan = clip;
  nan.frames[7].translations[0].y() = std::numeric_limits<double>::quiet_NaN();
  Clip shorter = clip;
  shorter.frames.resize(3);
  const auto rhythm = [&](const Clip& c, const SpeechRhythm& s, const BodyEvalOptions& o = {}) {
    return error_of([&] { rhythm_alignment(c, bones, s, o); });
  };
  const auto with = [&](auto edit) {
    SpeechRhythm s = speech;
    edit(s);
    return s;
  };
  EXPECT_THAT(rhythm(empty, speech), HasSubstr("the motion has no frames"));
  EXPECT_THAT(rhythm(nan, speech), HasSubstr("frame 7: joint"));
  EXPECT_THAT(rhythm(shorter, speech), HasSubstr("has 3 frames, this metric needs at least 7"));
  EXPECT_THAT(rhythm(clip, with([](SpeechRhythm& s) { s.duration = 12.0; })),
              HasSubstr("the motion lasts 10.000 s and the speech 12.000 s"));
  EXPECT_THAT(rhythm(clip, with([](SpeechRhythm& s) { s.envelope.resize(500); })),
              HasSubstr("the envelope covers 5.000 s"));
  EXPECT_THAT(rhythm(clip, with([](SpeechRhythm& s) { s.envelope[3] = NAN; })),
              HasSubstr("envelope frame 3 is not finite"));
  EXPECT_THAT(rhythm(clip, with([](SpeechRhythm& s) { s.onsets[2] = NAN; })),
              HasSubstr("speech onset 2 at nan s is outside"));
  EXPECT_THAT(rhythm(clip, with([](SpeechRhythm& s) { s.onsets[0] = 11.0; })),
              HasSubstr("speech onset 0 at 11 s is outside [0, 10] s"));
  EXPECT_THAT(rhythm(clip, with([](SpeechRhythm& s) { s.onsets.clear(); })),
              HasSubstr("no onsets"));
  EXPECT_THAT(rhythm(clip, with([](SpeechRhythm& s) { s.envelope_rate = 0.0; })),
              HasSubstr("envelope rate 0"));
  BodyEvalOptions long_shift;
  long_shift.min_shift_seconds = 6.0;
  EXPECT_THAT(rhythm(clip, speech, long_shift),
              HasSubstr("too short for the shifted-onset z-score"));
  BodyEvalOptions bad_sigma;
  bad_sigma.beat_sigma_seconds = 0.0;
  EXPECT_THAT(rhythm(clip, speech, bad_sigma), HasSubstr("option beat_sigma_seconds = 0"));

  EXPECT_THAT(error_of([&] { foot_skating(empty, bones); }), HasSubstr("has no frames"));
  EXPECT_THAT(error_of([&] { foot_skating(nan, bones); }), HasSubstr("non-finite"));
  EXPECT_THAT(error_of([&] { transition_roughness(shorter, bones, std::vector<double>{0.05}); }),
              HasSubstr("needs at least 5"));
  EXPECT_THAT(error_of([&] { transition_roughness(clip, bones, std::vector<double>{10.5}); }),
              HasSubstr("join 0 at 10.5 s is not inside the motion"));
  std::vector<double> dense_joins;
  for (int i = 1; i < 100; ++i) dense_joins.push_back(i / 10.0);
  EXPECT_THAT(error_of([&] { transition_roughness(clip, bones, dense_joins); }),
              HasSubstr("joins too dense"));
  EXPECT_THAT(error_of([&] { diversity(clip, shorter, bones); }),
              HasSubstr("diversity needs equal lengths"));
  const Clip bandai = [] {
    Clip c;
    c.skeleton = motion::test::make_bandai_like_skeleton().skeleton;
    c.frames = {c.skeleton.rest_pose()};
    return c;
  }();
  EXPECT_THAT(error_of([&] { diversity(clip, bandai, bones); }), HasSubstr("different skeletons"));
  const std::vector<SemanticCue> nan_tag = {{text::SemanticKind::yes, NAN}};
  EXPECT_THAT(error_of([&] { semantic_coverage(nan_tag, {}); }),
              HasSubstr("semantic tag 0 has a non-finite stroke time"));
}

// The ZEGGS take with its speech (onsets and RMS envelope at the clip's rate), when the shared
// data is there.
struct ZeggsTake {
  Clip clip;
  motion::BoneMap bones;
  BodyEvalOptions options;
  audio::Features features;
  SpeechRhythm speech;
};
std::optional<ZeggsTake> load_zeggs() {
  const auto bvh = orate::test::data_file("mocap/zeggs/067_Speech_2_x_1_0.bvh");
  const auto wav = orate::test::data_file("mocap/zeggs/067_Speech_2_x_1_0.wav");
  if (bvh.empty() || wav.empty()) return std::nullopt;
  ZeggsTake take;
  take.clip = motion::read_bvh(bvh);
  take.bones = motion::map_bones(take.clip.skeleton, bvh.string());
  take.options.up = motion::detect_up_axis(take.clip, take.bones);
  const audio::AudioBuffer speech_audio = audio::load_audio(wav);
  audio::FeatureOptions feature_options;
  feature_options.fps = take.clip.frame_rate;
  take.features = audio::extract_features(speech_audio, feature_options);
  take.speech.onsets = take.features.onsets;
  take.speech.envelope = take.features.rms;
  take.speech.envelope_rate = take.features.fps;
  take.speech.duration = speech_audio.duration();
  return take;
}

// The human reference: the ZEGGS take's own motion against its own speech.
TEST(ZeggsReference, HumanMotionAgainstItsSpeech) {
  std::optional<ZeggsTake> zeggs = load_zeggs();
  if (!zeggs) GTEST_SKIP() << "shared data not available";
  const Clip& clip = zeggs->clip;
  const motion::BoneMap& bones = zeggs->bones;
  const BodyEvalOptions& options = zeggs->options;
  const audio::Features& features = zeggs->features;
  SpeechRhythm speech = zeggs->speech;
  const RhythmScores rms = rhythm_alignment(clip, bones, speech, options);
  speech.envelope = features.onset_strength;
  const RhythmScores flux = rhythm_alignment(clip, bones, speech, options);

  std::printf("ZEGGS 067 (%.1f s): %d speech onsets, %d motion maxima, %zu minima\n",
              speech.duration, rms.speech_onsets, rms.motion_beats, rms.minima.beat_times.size());
  for (const auto& [name, beats] :
       {std::pair{"maxima", rms.maxima}, std::pair{"minima", rms.minima}})
    std::printf("  beat alignment (%s): %.3f (over onsets %.3f), shifted %.3f +- %.3f, z %.2f\n",
                name, beats.score, beats.score_over_onsets, beats.shifted_mean, beats.shifted_std,
                beats.z_score);
  std::printf("  envelope correlation, RMS: %.3f at lag 0, best %.3f at %+.3f s\n",
              rms.envelope_correlation_at_zero, rms.envelope_correlation, rms.best_lag_seconds);
  std::printf("  envelope correlation, onset strength: %.3f at lag 0, best %.3f at %+.3f s\n",
              flux.envelope_correlation_at_zero, flux.envelope_correlation, flux.best_lag_seconds);
  const FootSkating skating = foot_skating(clip, bones, options);
  std::printf("  foot skating: %.2f cm/s mean, %.2f cm/s p95, contact %.1f%%\n",
              skating.mean_speed_cm_per_s, skating.p95_speed_cm_per_s,
              100.0 * skating.contact_fraction);
  std::vector<double> joins;
  for (double t = 2.0; t < clip.duration() - 1.0; t += 2.0) joins.push_back(t);
  const RoughnessScores rough = transition_roughness(clip, bones, joins, options);
  std::printf("  roughness at fake joins every 2 s: %.2f (mean %.2f)\n", rough.roughness,
              rough.mean_join_ratio);

  // Strokes land on onsets well above chance and holds do not (docs/body-eval.md: z from 2.3 to
  // 4.5 for the maxima and from -1.2 to 1.2 for the minima over the parameter ranges tried).
  EXPECT_GT(rms.maxima.z_score, kHumanStrokeZ);
  EXPECT_GT(rms.maxima.z_score, rms.minima.z_score + kHumanStrokeZ);
  EXPECT_GT(rms.envelope_correlation, 0.0);
  EXPECT_GT(skating.contact_fraction, 0.5);
}

// The rhythm measure on the issue 18 references: the same motion reversed in time, and a still
// pose (the take's first frame) with capture-like noise, which must score no rhythm.
TEST(ZeggsReference, ReversedAndStillWithNoise) {
  const std::optional<ZeggsTake> zeggs = load_zeggs();
  if (!zeggs) GTEST_SKIP() << "shared data not available";
  const Clip& clip = zeggs->clip;
  const motion::BoneMap& bones = zeggs->bones;
  const BodyEvalOptions& options = zeggs->options;
  const SpeechRhythm& speech = zeggs->speech;

  Clip reversed = clip;
  std::reverse(reversed.frames.begin(), reversed.frames.end());
  // Still with noise: every joint's rotation off by up to ~0.3 degrees, the root by ~1 mm (the
  // take is in centimetres), fresh each frame.
  Clip noisy = clip;
  std::mt19937 random(18);
  std::normal_distribution<double> degrees(0.0, 0.3), centimetres(0.0, 0.1);
  for (auto& pose : noisy.frames) {
    pose = clip.frames.front();
    for (auto& rotation : pose.rotations)
      rotation = rotation * motion::quat_from_euler_degrees(
                                {degrees(random), degrees(random), degrees(random)},
                                motion::EulerOrder{});
    pose.translations[0] += Vec3(centimetres(random), centimetres(random), centimetres(random));
  }
  const RhythmScores real = rhythm_alignment(clip, bones, speech, options);
  const RhythmScores back = rhythm_alignment(reversed, bones, speech, options);
  const RhythmScores still = rhythm_alignment(noisy, bones, speech, options);
  BodyEvalOptions no_floor = options;
  no_floor.min_stroke_cm = 0.0;
  no_floor.min_stroke_range_fraction = 0.0;
  const RhythmScores still_unfloored = rhythm_alignment(noisy, bones, speech, no_floor);
  std::printf("ZEGGS 067 strokes: real %d beats z %.2f; reversed %d beats z %.2f; still + noise "
              "%d beats z %.2f (without the stroke floor: %d beats z %.2f); envelope r %.3f / "
              "%.3f / %.3f\n",
              real.motion_beats, real.maxima.z_score, back.motion_beats, back.maxima.z_score,
              still.motion_beats, still.maxima.z_score, still_unfloored.motion_beats,
              still_unfloored.maxima.z_score, real.envelope_correlation_at_zero,
              back.envelope_correlation_at_zero, still.envelope_correlation_at_zero);
  EXPECT_GT(real.maxima.z_score, kHumanStrokeZ);
  // The noise's wiggles are found as beats without the floor, and none is a stroke with it.
  EXPECT_GT(still_unfloored.motion_beats, 10);
  EXPECT_EQ(still.motion_beats, 0);
  EXPECT_EQ(still.maxima.z_score, 0.0);
  // The floor keeps nearly all of the human's strokes.
  const RhythmScores real_unfloored = rhythm_alignment(clip, bones, speech, no_floor);
  EXPECT_GE(real.motion_beats, real_unfloored.motion_beats * 9 / 10);
}

}  // namespace
}  // namespace orate::body
