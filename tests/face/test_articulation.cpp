#include <gtest/gtest.h>

#include <cmath>

#include "lip_test_tracks.hpp"
#include "orate/core/error.hpp"
#include "orate/face/articulation.hpp"
#include "orate/face/lip_metrics.hpp"

namespace orate::face {
namespace {

using test_tracks::make_track;
using test_tracks::midpoint;
using enum BlendShape;

constexpr float kTolerance = 1e-5f;

// What a poor model might output: mouth wide open everywhere, lips parted, a blink held.
FaceTrack open_mouth(const speech::SpeechTrack& speech, double fps = 30.0) {
  auto frames = static_cast<int>(std::floor(speech.audio.duration() * fps)) + 1;
  auto face = FaceTrack::neutral(fps, frames);
  for (int f = 0; f < frames; ++f) {
    face.set(f, jawOpen, 0.5f);
    face.set(f, mouthLowerDownLeft, 0.3f);
    face.set(f, mouthLowerDownRight, 0.3f);
    face.set(f, mouthFunnel, 0.3f);
    face.set(f, mouthStretchLeft, 0.4f);
    face.set(f, tongueOut, 0.2f);
    face.set(f, eyeBlinkLeft, 0.7f);
    face.set(f, browInnerUp, 0.4f);
  }
  return face;
}

speech::SpeechTrack sample_speech() {
  // 0 SIL, 1 B, 2 AA, 3 F, 4 AA, 5 W, 6 UW, 7 M, 8 SIL (long), 9 P, 10 AA, 11 SIL
  return make_track({{"SIL", 0.4}, {"B", 0.07}, {"AA", 0.25}, {"F", 0.1}, {"AA", 0.25},
                     {"W", 0.06}, {"UW", 0.25}, {"M", 0.09}, {"SIL", 1.0}, {"P", 0.02},
                     {"AA", 0.3}, {"SIL", 0.4}});
}

TEST(Correction, ClosesEveryBilabialEvenShorterThanAFrame) {
  auto speech = sample_speech();
  auto raw = open_mouth(speech);
  EXPECT_EQ(bilabial_closure(raw, speech).closed, 0);
  auto fixed = correct_articulation(raw, speech, {});
  EXPECT_NO_THROW(check_face_track(fixed));
  auto report = bilabial_closure(fixed, speech);
  EXPECT_EQ(report.total, 3);
  EXPECT_EQ(report.closed, 3);
  CorrectionOptions defaults;
  for (std::size_t i : {1u, 7u, 9u}) {
    double t = midpoint(speech, i);
    EXPECT_LE(fixed.sample(jawOpen, t), defaults.bilabial_jaw_max + kTolerance);
    EXPECT_NEAR(fixed.sample(mouthClose, t), fixed.sample(jawOpen, t), kTolerance);
    EXPECT_GE(fixed.sample(mouthPressLeft, t),
              defaults.bilabial_press * (i == 7 ? 0.5 : 1.0) - kTolerance);
    EXPECT_LT(fixed.sample(tongueOut, t), kTolerance);
  }
}

TEST(Correction, LowerLipToTeethOnLabiodentals) {
  auto speech = sample_speech();
  auto fixed = correct_articulation(open_mouth(speech), speech, {});
  CorrectionOptions defaults;
  double t = midpoint(speech, 3);
  EXPECT_LE(fixed.sample(jawOpen, t), defaults.labiodental_jaw_max + kTolerance);
  EXPECT_GE(fixed.sample(mouthRollLower, t), defaults.labiodental_roll_lower - kTolerance);
  EXPECT_GE(fixed.sample(mouthUpperUpLeft, t), defaults.labiodental_upper_up - kTolerance);
  EXPECT_LE(fixed.sample(mouthLowerDownLeft, t), defaults.lip_part_max + kTolerance);
  EXPECT_LT(fixed.sample(mouthClose, t), kTolerance);
}

TEST(Correction, RoundsOnRoundedSounds) {
  auto speech = sample_speech();
  auto fixed = correct_articulation(open_mouth(speech), speech, {});
  for (std::size_t i : {5u, 6u}) {
    double t = midpoint(speech, i);
    EXPECT_GE(fixed.sample(mouthPucker, t), 0.45f - kTolerance) << i;
    EXPECT_LE(fixed.sample(mouthStretchLeft, t), 0.1f + kTolerance) << i;
  }
  CorrectionOptions off;
  off.rounding = false;
  auto unrounded = correct_articulation(open_mouth(speech), speech, off);
  EXPECT_LT(unrounded.sample(mouthPucker, midpoint(speech, 6)), kTolerance);
}

TEST(Correction, PausesRestWithOnlyBreathingAndTheUpperFaceIsUntouched) {
  auto speech = sample_speech();
  auto raw = open_mouth(speech);
  auto fixed = correct_articulation(raw, speech, {});
  CorrectionOptions defaults;
  const auto& pause = speech.phonemes[8];
  int checked = 0;
  for (int f = 0; f < fixed.frame_count; ++f) {
    Seconds t = fixed.frame_time(f);
    for (BlendShape s : {eyeBlinkLeft, browInnerUp}) ASSERT_EQ(fixed.at(f, s), raw.at(f, s));
    // Deep in the pause (beyond the relaxation ramp from the speech on either side).
    if (t < pause.start + defaults.silence_ramp_seconds || t > pause.end - defaults.silence_ramp_seconds)
      continue;
    ++checked;
    EXPECT_LE(fixed.at(f, jawOpen), defaults.breathing_amplitude + kTolerance) << t;
    EXPECT_NEAR(fixed.at(f, mouthClose), fixed.at(f, jawOpen), kTolerance) << t;
    for (BlendShape s : all_blend_shapes())
      if (is_lip_sync_channel(s) && s != jawOpen && s != mouthClose) {
        EXPECT_LT(fixed.at(f, s), kTolerance) << name(s) << " at " << t;
      }
  }
  EXPECT_GT(checked, 15);
  // A vowel far from every rule keeps the model's jaw.
  EXPECT_NEAR(fixed.sample(jawOpen, midpoint(speech, 10)), 0.5f, kTolerance);
}

TEST(Correction, NeverLetsTheLipsOverClose) {
  auto speech = sample_speech();
  auto raw = open_mouth(speech);
  for (int f = 0; f < raw.frame_count; ++f) raw.set(f, mouthClose, 0.9f);
  auto fixed = correct_articulation(raw, speech, {});
  for (int f = 0; f < fixed.frame_count; ++f)
    ASSERT_LE(fixed.at(f, mouthClose), fixed.at(f, jawOpen) + kTolerance) << f;
}

TEST(Correction, WorksAtOtherFrameRatesAndOffsets) {
  auto speech = sample_speech();
  auto raw = open_mouth(speech, 60.0);
  EXPECT_EQ(bilabial_closure(correct_articulation(raw, speech, {}), speech).rate(), 1.0);
  auto at24 = open_mouth(speech, 24.0);
  EXPECT_EQ(bilabial_closure(correct_articulation(at24, speech, {}), speech).rate(), 1.0);
}

TEST(Correction, WithoutPhonemesOnlyClamps) {
  speech::SpeechTrack empty;
  auto raw = FaceTrack::neutral(30.0, 3);
  raw.set(1, mouthClose, 0.4f);
  raw.set(1, jawOpen, 0.2f);
  auto fixed = correct_articulation(raw, empty, {});
  EXPECT_NEAR(fixed.at(1, mouthClose), 0.2f, kTolerance);
  EXPECT_NEAR(fixed.at(1, jawOpen), 0.2f, kTolerance);
}

TEST(Correction, BadInputIsRefused) {
  auto speech = sample_speech();
  auto raw = open_mouth(speech);
  CorrectionOptions options;
  options.bilabial_jaw_max = 0.01;  // below bilabial_jaw_min
  try {
    correct_articulation(raw, speech, options);
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bilabial_jaw_max"), std::string::npos) << e.what();
  }
  raw.set(4, jawOpen, std::nanf(""));
  try {
    correct_articulation(raw, speech, {});
    FAIL() << "accepted a NaN";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 4, jawOpen"), std::string::npos) << e.what();
  }
  auto broken = open_mouth(speech);
  broken.weights.pop_back();
  EXPECT_THROW(correct_articulation(broken, speech, {}), Error);
}

TEST(LipMetrics, ClosureCriteriaAreTheDocumentedOnes) {
  auto face = FaceTrack::neutral(30.0, 2);
  auto set_both = [&](BlendShape s, float v) {
    face.set(0, s, v);
    face.set(1, s, v);
  };
  set_both(jawOpen, 0.10f);
  set_both(mouthClose, 0.09f);
  EXPECT_TRUE(lips_closed(face, 0.01));
  set_both(mouthClose, 0.07f);  // gap 0.03 > 0.02
  EXPECT_FALSE(lips_closed(face, 0.01));
  set_both(jawOpen, 0.04f);
  set_both(mouthClose, 0.04f);  // no gap, but mouthClose below 0.05: a jaw at rest
  EXPECT_FALSE(lips_closed(face, 0.01));
  set_both(jawOpen, 0.1f);
  set_both(mouthClose, 0.1f);
  set_both(mouthUpperUpRight, 0.2f);
  EXPECT_FALSE(lips_closed(face, 0.01));
  set_both(mouthUpperUpRight, 0.0f);
  set_both(mouthFunnel, 0.2f);
  EXPECT_FALSE(lips_closed(face, 0.01));
}

}  // namespace
}  // namespace orate::face
