#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "lip_test_tracks.hpp"
#include "orate/audio/features.hpp"
#include "orate/core/error.hpp"
#include "orate/face/articulation.hpp"
#include "orate/face/coarticulation.hpp"
#include "orate/face/lip_metrics.hpp"
#include "orate/speech/tts.hpp"

namespace orate::face {
namespace {

using test_tracks::make_track;
using test_tracks::midpoint;
using enum BlendShape;

// Margins for comparisons between two conditions: differences smaller than this are noise.
constexpr float kClearlyMore = 0.05f;
constexpr float kRest = 1e-3f;
// The model alone lets the mouth start opening a little ahead of speech (pre-phonatory opening);
// the correction pass, not the model, enforces the rest pose in pauses.
constexpr float kNearlyRest = 0.02f;

float lip_gap(const FaceTrack& face, Seconds t) {
  return face.sample(jawOpen, t) - face.sample(mouthClose, t);
}

TEST(Coarticulation, OpensOnVowelsClosesOnBilabialsAndWritesOnlyLipChannels) {
  auto speech = make_track({{"SIL", 0.3}, {"M", 0.08}, {"AA", 0.2}, {"P", 0.08}, {"AA", 0.2},
                            {"SIL", 0.3}});
  auto features = audio::extract_features(speech.audio, {});
  auto face = coarticulate(speech, features, {});
  EXPECT_NO_THROW(check_face_track(face));
  EXPECT_DOUBLE_EQ(face.fps, 30.0);
  EXPECT_EQ(face.frame_count, static_cast<int>(std::floor(1.16 * 30.0 + 1e-9)) + 1);
  for (int f = 0; f < face.frame_count; ++f)
    for (BlendShape s : all_blend_shapes())
      if (!is_lip_sync_channel(s)) {
        ASSERT_EQ(face.at(f, s), 0.0f) << name(s);
      }
  double vowel = midpoint(speech, 2), m = midpoint(speech, 1), p = midpoint(speech, 3);
  EXPECT_GT(face.sample(jawOpen, vowel), 0.3f);
  EXPECT_GT(lip_gap(face, vowel), lip_gap(face, m) + kClearlyMore);
  EXPECT_GT(lip_gap(face, vowel), lip_gap(face, p) + kClearlyMore);
  EXPECT_GT(face.sample(mouthPressLeft, p), face.sample(mouthPressLeft, vowel) + kClearlyMore);
  // Pauses at the ends are (nearly) at rest.
  EXPECT_LT(face.at(0, jawOpen), kNearlyRest);
  EXPECT_LT(face.at(face.frame_count - 1, jawOpen), kNearlyRest);
}

TEST(Coarticulation, RoundingIsAnticipatedOverConsonants) {
  auto rounded = make_track({{"SIL", 0.3}, {"S", 0.1}, {"T", 0.06}, {"UW", 0.25}, {"SIL", 0.3}});
  auto spread = make_track({{"SIL", 0.3}, {"S", 0.1}, {"T", 0.06}, {"IY", 0.25}, {"SIL", 0.3}});
  auto a = coarticulate(rounded, audio::extract_features(rounded.audio, {}), {});
  auto b = coarticulate(spread, audio::extract_features(spread.audio, {}), {});
  double s_mid = midpoint(rounded, 1);
  EXPECT_GT(a.sample(mouthPucker, s_mid), b.sample(mouthPucker, s_mid) + kClearlyMore);
  EXPECT_GT(b.sample(mouthStretchLeft, s_mid), a.sample(mouthStretchLeft, s_mid));
  EXPECT_GT(a.sample(mouthPucker, midpoint(rounded, 3)), 0.4f);
}

TEST(Coarticulation, LipClosureIsAnticipated) {
  auto speech = make_track({{"SIL", 0.3}, {"AA", 0.25}, {"M", 0.1}, {"AA", 0.25}, {"SIL", 0.3}});
  auto face = coarticulate(speech, {}, {});
  // Closing starts before the nasal's sound: the gap at its onset is already well below the
  // vowel's, and the gap at its midpoint is gone.
  double vowel = midpoint(speech, 1), onset = speech.phonemes[2].start;
  EXPECT_LT(lip_gap(face, onset), 0.5f * lip_gap(face, vowel));
  EXPECT_LT(lip_gap(face, midpoint(speech, 2)), 0.03f);
}

TEST(Coarticulation, JawFollowsLoudnessLipsFollowPhonemes) {
  auto speech = make_track({{"SIL", 0.3}, {"AA", 0.25, 0.03f}, {"T", 0.08}, {"AA", 0.25, 0.6f},
                            {"SIL", 0.3}});
  auto face = coarticulate(speech, audio::extract_features(speech.audio, {}), {});
  float quiet = face.sample(jawOpen, midpoint(speech, 1));
  float loud = face.sample(jawOpen, midpoint(speech, 3));
  EXPECT_GT(loud, 1.5f * quiet);
  // Lip shape is the phoneme's in both.
  EXPECT_NEAR(face.sample(mouthStretchLeft, midpoint(speech, 1)),
              face.sample(mouthStretchLeft, midpoint(speech, 3)), kClearlyMore);
}

TEST(Coarticulation, FastSpeechKeepsMoreOfItsTargetsWithRateAdaptation) {
  std::vector<test_tracks::Phone> phones = {{"SIL", 0.3}};
  for (int i = 0; i < 6; ++i) {
    phones.push_back({"B", 0.03});
    phones.push_back({"AA", 0.04});
  }
  phones.push_back({"SIL", 0.3});
  auto fast = make_track(phones);
  CoarticulationOptions fixed, adaptive;
  fixed.rate_adaptation = 0.0;
  adaptive.rate_adaptation = 1.0;
  fixed.fps = adaptive.fps = 100.0;  // fine enough to see 40 ms vowels
  auto a = coarticulate(fast, {}, fixed);
  auto b = coarticulate(fast, {}, adaptive);
  float swing_fixed = 0.0f, swing_adaptive = 0.0f;
  for (std::size_t i = 2; i + 1 < fast.phonemes.size(); i += 2) {
    double t = midpoint(fast, i);
    swing_fixed += lip_gap(a, t);
    swing_adaptive += lip_gap(b, t);
  }
  EXPECT_GT(swing_adaptive, swing_fixed * 1.2f);
}

TEST(Coarticulation, WorksForMandarinSymbols) {
  auto speech = make_track({{"SIL", 0.3}, {"N", 0.08}, {"IY", 0.15}, {"KH", 0.08}, {"AA", 0.2},
                            {"TS", 0.1}, {"UE", 0.2}, {"B", 0.08}, {"AA", 0.2}, {"SIL", 0.3}},
                           "cmn");
  auto face = correct_articulation(coarticulate(speech, audio::extract_features(speech.audio, {}), {}),
                                   speech, {});
  EXPECT_NO_THROW(check_face_track(face));
  EXPECT_GT(face.sample(mouthPucker, midpoint(speech, 6)), 0.3f);
  EXPECT_EQ(bilabial_closure(face, speech).rate(), 1.0);
}

TEST(Coarticulation, LooksAheadAtMostItsReach) {
  // Two utterances that differ only after 1.0 s: frames before 1.0 s minus the reach and the lead
  // must be identical (features left out so the loudness reference does not couple them).
  auto a = make_track({{"SIL", 0.3}, {"AA", 0.3}, {"T", 0.4}, {"IY", 0.3}, {"SIL", 0.3}});
  auto b = make_track({{"SIL", 0.3}, {"AA", 0.3}, {"T", 0.4}, {"UW", 0.3}, {"SIL", 0.3}});
  CoarticulationOptions options;
  auto fa = coarticulate(a, {}, options), fb = coarticulate(b, {}, options);
  ASSERT_EQ(fa.frame_count, fb.frame_count);
  double independent = 1.0 - options.max_reach_seconds - options.lead_seconds;
  int checked = 0;
  for (int f = 0; f < fa.frame_count && fa.frame_time(f) < independent; ++f, ++checked)
    for (BlendShape s : all_blend_shapes()) ASSERT_EQ(fa.at(f, s), fb.at(f, s)) << f << name(s);
  EXPECT_GT(checked, 10);
  EXPECT_GT(std::abs(fa.sample(mouthPucker, 1.15) - fb.sample(mouthPucker, 1.15)), kClearlyMore);
}

TEST(Coarticulation, OtherFrameRates) {
  auto speech = make_track({{"SIL", 0.2}, {"M", 0.08}, {"AA", 0.2}, {"SIL", 0.2}});
  CoarticulationOptions options;
  options.fps = 60.0;
  auto face = coarticulate(speech, audio::extract_features(speech.audio, {}), options);
  EXPECT_DOUBLE_EQ(face.fps, 60.0);
  EXPECT_EQ(face.frame_count, static_cast<int>(std::floor(0.68 * 60.0 + 1e-9)) + 1);
}

TEST(Coarticulation, OptionsOutOfRangeAreRefused) {
  auto speech = make_track({{"SIL", 0.2}, {"AA", 0.2}, {"SIL", 0.2}});
  auto bad = [&](auto change, const char* field) {
    CoarticulationOptions options;
    change(options);
    try {
      coarticulate(speech, {}, options);
      ADD_FAILURE() << field << " accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  bad([](auto& o) { o.fps = -1.0; }, "fps");
  bad([](auto& o) { o.lip_strength = 3.0; }, "lip_strength");
  bad([](auto& o) { o.coarticulation = 0.1; }, "coarticulation");
  bad([](auto& o) { o.rate_adaptation = 1.5; }, "rate_adaptation");
  bad([](auto& o) { o.lead_seconds = 0.5; }, "lead_seconds");
  bad([](auto& o) { o.max_reach_seconds = 2.0; }, "max_reach_seconds");
  bad([](auto& o) { o.jaw.gain_max = 0.1; }, "gain_max");
}

// Audio only: a vowel, a hiss, a vowel, between silences.
audio::AudioBuffer vowel_hiss_vowel() {
  audio::AudioBuffer audio;
  std::mt19937 random(7);
  std::normal_distribution<float> noise(0.0f, 0.1f);
  auto add = [&](double seconds, auto&& sample) {
    auto n = static_cast<long>(seconds * audio.sample_rate);
    for (long i = 0; i < n; ++i) {
      double t = static_cast<double>(audio.samples.size()) / audio.sample_rate;
      audio.samples.push_back(static_cast<float>(sample(t)));
    }
  };
  auto vowel = [](double t) {
    double s = 0.0;
    for (int h = 1; h <= 10; ++h) s += std::sin(2.0 * std::numbers::pi * 140.0 * h * t) / h;
    return 0.2 * s;
  };
  float previous = 0.0f;
  auto hiss = [&](double) {  // first difference of white noise: most energy at high frequencies
    float x = noise(random), y = x - previous;
    previous = x;
    return y;
  };
  add(0.4, [](double) { return 0.0; });
  add(0.4, vowel);
  add(0.2, hiss);
  add(0.4, vowel);
  add(0.4, [](double) { return 0.0; });
  return audio;
}

TEST(AudioLips, JawFollowsLoudnessAndSilenceRests) {
  auto features = audio::extract_features(vowel_hiss_vowel(), {});
  auto face = coarticulate_audio(features, {});
  EXPECT_NO_THROW(check_face_track(face));
  EXPECT_EQ(face.frame_count, features.frame_count);
  EXPECT_GT(face.sample(jawOpen, 0.6), 0.3f);
  EXPECT_GT(face.sample(jawOpen, 1.2), 0.3f);
  for (double t : {0.1, 1.7}) {
    EXPECT_LT(face.sample(jawOpen, t), kRest) << t;
    EXPECT_LT(face.sample(mouthStretchLeft, t), kRest) << t;
  }
  // The hiss: teeth close, lips spread.
  EXPECT_LT(face.sample(jawOpen, 0.9), face.sample(jawOpen, 0.6));
  EXPECT_GT(face.sample(mouthStretchLeft, 0.9), face.sample(mouthStretchLeft, 0.6) + kClearlyMore);
}

TEST(AudioLips, TrackWithoutPhonemesFallsBackToAudio) {
  speech::SpeechTrack speech;
  speech.audio = vowel_hiss_vowel();
  auto features = audio::extract_features(speech.audio, {});
  auto from_speech = coarticulate(speech, features, {});
  auto from_audio = coarticulate_audio(features, {});
  EXPECT_EQ(from_speech.weights, from_audio.weights);
}

TEST(AudioLips, EmptyFeaturesGiveAnEmptyTrack) {
  auto face = coarticulate_audio(audio::Features{}, {});
  EXPECT_EQ(face.frame_count, 0);
  audio::Features no_mels;
  no_mels.frame_count = 3;
  no_mels.rms.assign(3, 0.1f);
  EXPECT_THROW(coarticulate_audio(no_mels, {}), Error);
}

TEST(Coarticulation, SynthesisedSpeechClosesOnEveryBilabialAfterCorrection) {
  auto speech = speech::synthesize("Peter Piper picked a peck of pickled peppers, maybe.", {});
  auto features = audio::extract_features(speech.audio, {});
  auto raw = coarticulate(speech, features, {});
  auto fixed = correct_articulation(raw, speech, {});
  auto before = bilabial_closure(raw, speech), after = bilabial_closure(fixed, speech);
  EXPECT_GE(before.total, 8);
  EXPECT_EQ(after.total, before.total);
  EXPECT_EQ(after.closed, after.total);
  EXPECT_GE(before.rate(), 0.5) << "the model alone should close most of them";
}

}  // namespace
}  // namespace orate::face
