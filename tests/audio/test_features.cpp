// Per-frame features on signals whose answer is known: tones, clicks, silence, noise, real speech.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "orate/audio/audio.hpp"
#include "orate/audio/features.hpp"
#include "orate/core/error.hpp"
#include "test_data.hpp"

using orate::audio::AudioBuffer;
using orate::audio::extract_features;
using orate::audio::FeatureOptions;
using orate::audio::Features;
using orate::audio::kInternalSampleRate;

namespace {

constexpr double kF0RelativeTolerance = 0.01;
constexpr float kVoicedVoicing = 0.9f;  // a pure tone is almost perfectly periodic
constexpr double kMaxNoiseVoicedFraction = 0.1;
constexpr float kSilentRms = 1e-6f;
constexpr float kFloatTolerance = 1e-4f;
// Frames this close to the ends see zero padding and are left out of pitch checks.
constexpr int kEdgeFrames = 3;

AudioBuffer tone(double hz, double seconds, double amplitude = 0.5,
                 int rate = kInternalSampleRate) {
  AudioBuffer audio;
  audio.sample_rate = rate;
  audio.samples.resize(static_cast<std::size_t>(std::llround(seconds * rate)));
  for (std::size_t i = 0; i < audio.samples.size(); ++i)
    audio.samples[i] = static_cast<float>(
        amplitude * std::sin(2.0 * std::numbers::pi * hz * static_cast<double>(i) / rate));
  return audio;
}

AudioBuffer silence(double seconds) {
  AudioBuffer audio;
  audio.samples.assign(static_cast<std::size_t>(seconds * kInternalSampleRate), 0.0f);
  return audio;
}

AudioBuffer white_noise(double seconds, double amplitude, unsigned seed) {
  AudioBuffer audio = silence(seconds);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  for (float& x : audio.samples) x = static_cast<float>(amplitude) * uniform(rng);
  return audio;
}

}  // namespace

class TonePitch : public ::testing::TestWithParam<double> {};

TEST_P(TonePitch, F0WithinOnePercentAndVoiced) {
  const double hz = GetParam();
  const auto features = extract_features(tone(hz, 2.0));
  ASSERT_GT(features.frame_count, 2 * kEdgeFrames);
  for (int i = kEdgeFrames; i < features.frame_count - kEdgeFrames; ++i) {
    ASSERT_NEAR(features.f0[i], hz, kF0RelativeTolerance * hz) << "frame " << i;
    ASSERT_GT(features.voicing[i], kVoicedVoicing) << "frame " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Pitches, TonePitch, ::testing::Values(80.0, 150.0, 220.0, 330.0, 450.0),
                         [](const auto& test_info) {
                           return std::to_string(static_cast<int>(test_info.param)) + "Hz";
                         });

TEST(Features, ToneAtAnotherSampleRate) {
  constexpr double kHz = 220.0;
  const auto features = extract_features(tone(kHz, 1.0, 0.5, 44100));
  for (int i = kEdgeFrames; i < features.frame_count - kEdgeFrames; ++i)
    ASSERT_NEAR(features.f0[i], kHz, kF0RelativeTolerance * kHz) << "frame " << i;
}

TEST(Features, ToneRmsAndMelPeak) {
  constexpr double kHz = 1000.0;
  constexpr double kAmplitude = 0.5;
  FeatureOptions options;
  const auto features = extract_features(tone(kHz, 1.0, kAmplitude), options);
  const int middle = features.frame_count / 2;
  EXPECT_NEAR(features.rms[middle], kAmplitude / std::numbers::sqrt2, 0.01);
  // The band whose centre is nearest 1 kHz holds the most power.
  const auto mel = features.log_mel_frame(middle);
  const auto loudest = std::max_element(mel.begin(), mel.end()) - mel.begin();
  auto hz_to_mel = [](double f) { return 2595.0 * std::log10(1.0 + f / 700.0); };
  const double lo = hz_to_mel(options.mel_fmin), hi = hz_to_mel(options.mel_fmax);
  const double band_of_tone = (hz_to_mel(kHz) - lo) / (hi - lo) * (options.n_mels + 1) - 1.0;
  EXPECT_NEAR(static_cast<double>(loudest), band_of_tone, 1.0);
}

TEST(Features, ClickTrainOnsetsWithinOneFrame) {
  constexpr double kSeconds = 5.0;
  constexpr double kFirstClick = 0.26;  // between frame centres on purpose
  constexpr double kClickPeriod = 0.5;
  AudioBuffer audio = silence(kSeconds);
  std::vector<double> clicks;
  for (double t = kFirstClick; t < kSeconds - 0.1; t += kClickPeriod) {
    clicks.push_back(t);
    const auto at = static_cast<std::size_t>(std::llround(t * kInternalSampleRate));
    for (int k = 0; k < 16; ++k)  // a 1 ms decaying click
      audio.samples[at + k] = static_cast<float>(0.8 * std::exp(-0.3 * k) * (k % 2 ? -1 : 1));
  }
  FeatureOptions options;
  const auto features = extract_features(audio, options);
  ASSERT_EQ(features.onsets.size(), clicks.size());
  const double one_frame = 1.0 / options.fps;
  for (std::size_t i = 0; i < clicks.size(); ++i)
    EXPECT_NEAR(features.onsets[i], clicks[i], one_frame) << "click " << i;
  // The envelope itself peaks in the frame nearest each click.
  for (double t : clicks) {
    const int nearest = static_cast<int>(std::lround(t * options.fps));
    const int lo = std::max(0, nearest - 1), hi = std::min(features.frame_count - 1, nearest + 1);
    float local = 0.0f;
    for (int i = lo; i <= hi; ++i) local = std::max(local, features.onset_strength[i]);
    EXPECT_GT(local, 1.0f) << t;
  }
}

TEST(Features, SilenceHasNoEventsAndNoPitch) {
  const auto features = extract_features(silence(3.0));
  ASSERT_EQ(features.frame_count, 91);
  for (int i = 0; i < features.frame_count; ++i) {
    EXPECT_LT(features.rms[i], kSilentRms);
    EXPECT_EQ(features.f0[i], 0.0f);
    EXPECT_EQ(features.voicing[i], 0.0f);
    EXPECT_EQ(features.onset_strength[i], 0.0f);
  }
  EXPECT_TRUE(features.onsets.empty());
  EXPECT_TRUE(features.accents.empty());
  // A constant log-mel vector x has c0 = sqrt(n_mels) * x and no other cepstral energy: checks the
  // orthonormal DCT-II.
  const auto mel = features.log_mel_frame(10);
  const auto mfcc = features.mfcc_frame(10);
  EXPECT_NEAR(mfcc[0], std::sqrt(static_cast<float>(features.n_mels)) * mel[0],
              kFloatTolerance * std::abs(mfcc[0]));
  for (int k = 1; k < features.n_mfcc; ++k) EXPECT_NEAR(mfcc[k], 0.0f, 1e-3f);
  for (float sd : features.log_mel_stats.stddev) EXPECT_GE(sd, 1e-5f);
}

TEST(Features, QuietNoiseBelowTheGateIsSilent) {
  const auto features = extract_features(white_noise(2.0, 1e-4, 3));
  EXPECT_TRUE(features.onsets.empty());
  EXPECT_TRUE(features.accents.empty());
  for (float f : features.f0) EXPECT_EQ(f, 0.0f);
}

TEST(Features, WhiteNoiseIsMostlyUnvoiced) {
  const auto features = extract_features(white_noise(3.0, 0.3, 11));
  int voiced = 0;
  for (int i = 0; i < features.frame_count; ++i)
    if (features.f0[i] > 0.0f) ++voiced;
  EXPECT_LE(voiced, kMaxNoiseVoicedFraction * features.frame_count);
  EXPECT_LT(features.onsets.size(), 10u) << "stationary noise should have few onsets";
}

TEST(Features, FrameLayout) {
  struct Case {
    double seconds;
    double fps;
    int frames;
  };
  for (const auto& c :
       {Case{1.0, 30.0, 31}, Case{1.01, 30.0, 31}, Case{0.999, 30.0, 30}, Case{10.0, 30.0, 301},
        Case{2.0, 25.0, 51}, Case{1.0, 100.0, 101}, Case{0.001, 30.0, 1}}) {
    FeatureOptions options;
    options.fps = c.fps;
    options.start_time = 12.5;
    const AudioBuffer audio = tone(200.0, c.seconds);
    const auto f = extract_features(audio, options);
    const int documented = static_cast<int>(std::floor(audio.duration() * c.fps + 1e-9)) + 1;
    EXPECT_EQ(f.frame_count, c.frames) << c.seconds << " s at " << c.fps;
    EXPECT_EQ(f.frame_count, documented);
    const auto n = static_cast<std::size_t>(f.frame_count);
    EXPECT_EQ(f.log_mel.size(), n * options.n_mels);
    EXPECT_EQ(f.mfcc.size(), n * options.n_mfcc);
    EXPECT_EQ(f.rms.size(), n);
    EXPECT_EQ(f.f0.size(), n);
    EXPECT_EQ(f.voicing.size(), n);
    EXPECT_EQ(f.onset_strength.size(), n);
    EXPECT_EQ(f.log_mel_stats.mean.size(), static_cast<std::size_t>(options.n_mels));
    EXPECT_EQ(f.mfcc_stats.stddev.size(), static_cast<std::size_t>(options.n_mfcc));
    EXPECT_DOUBLE_EQ(f.frame_time(0), 12.5);
    EXPECT_DOUBLE_EQ(f.frame_time(f.frame_count - 1), 12.5 + (f.frame_count - 1) / c.fps);
  }
  const auto empty = extract_features(AudioBuffer{});
  EXPECT_EQ(empty.frame_count, 0);
  EXPECT_TRUE(empty.log_mel.empty());
  EXPECT_TRUE(empty.onsets.empty());
}

TEST(Features, FramesAreCentredOnTheirTime) {
  // A burst in the middle of silence shows its energy in the frame whose centre it covers.
  AudioBuffer audio = silence(2.0);
  constexpr double kBurstTime = 1.0;
  const auto centre = static_cast<std::size_t>(kBurstTime * kInternalSampleRate);
  for (std::size_t i = centre - 40; i < centre + 40; ++i) audio.samples[i] = 0.5f;
  const auto f = extract_features(audio);
  const auto loudest = std::max_element(f.rms.begin(), f.rms.end()) - f.rms.begin();
  EXPECT_EQ(loudest, 30);
  EXPECT_DOUBLE_EQ(f.frame_time(30), kBurstTime);
}

TEST(Features, StartTimeShiftsEventTimes) {
  AudioBuffer audio = silence(2.0);
  audio.samples[static_cast<std::size_t>(0.7 * kInternalSampleRate)] = 0.9f;
  FeatureOptions shifted;
  shifted.start_time = 100.0;
  const auto a = extract_features(audio);
  const auto b = extract_features(audio, shifted);
  ASSERT_EQ(a.onsets.size(), 1u);
  ASSERT_EQ(b.onsets.size(), 1u);
  EXPECT_NEAR(b.onsets[0] - a.onsets[0], 100.0, 1e-9);
  EXPECT_EQ(a.log_mel, b.log_mel);
}

TEST(Features, NonFiniteSamplesDoNotPoisonFrames) {
  AudioBuffer audio = tone(220.0, 1.0);
  audio.samples[8000] = std::numeric_limits<float>::quiet_NaN();
  audio.samples[8001] = std::numeric_limits<float>::infinity();
  const auto f = extract_features(audio);
  for (float x : f.log_mel) ASSERT_TRUE(std::isfinite(x));
  for (float x : f.mfcc) ASSERT_TRUE(std::isfinite(x));
  for (float x : f.rms) ASSERT_TRUE(std::isfinite(x));
  for (float x : f.f0) ASSERT_TRUE(std::isfinite(x));
}

TEST(Features, NormalizationStatsMatchTheFrames) {
  const auto f = extract_features(white_noise(1.0, 0.2, 5));
  for (int d = 0; d < f.n_mels; ++d) {
    double sum = 0.0, sum_sq = 0.0;
    for (int i = 0; i < f.frame_count; ++i) {
      const double v = f.log_mel_frame(i)[d];
      sum += v;
      sum_sq += v * v;
    }
    const double mean = sum / f.frame_count;
    const double sd = std::sqrt(std::max(0.0, sum_sq / f.frame_count - mean * mean));
    EXPECT_NEAR(f.log_mel_stats.mean[d], mean, 1e-3);
    EXPECT_NEAR(f.log_mel_stats.stddev[d], std::max(sd, 1e-5), 1e-3);
  }
}

TEST(Features, InvalidOptionsThrow) {
  const AudioBuffer audio = tone(200.0, 0.5);
  struct Case {
    const char* name;
    std::function<void(FeatureOptions&)> change;
  };
  const std::vector<Case> cases = {
      {"fps zero", [](FeatureOptions& o) { o.fps = 0.0; }},
      {"fps negative", [](FeatureOptions& o) { o.fps = -30.0; }},
      {"fps too high", [](FeatureOptions& o) { o.fps = 1001.0; }},
      {"fps NaN", [](FeatureOptions& o) { o.fps = std::nan(""); }},
      {"n_mels too few", [](FeatureOptions& o) { o.n_mels = 7; }},
      {"n_mels too many", [](FeatureOptions& o) { o.n_mels = 129; }},
      {"n_mfcc zero", [](FeatureOptions& o) { o.n_mfcc = 0; }},
      {"n_mfcc above n_mels", [](FeatureOptions& o) { o.n_mfcc = o.n_mels + 1; }},
      {"window too short", [](FeatureOptions& o) { o.window_seconds = 0.004; }},
      {"window too long", [](FeatureOptions& o) { o.window_seconds = 0.2; }},
      {"mel_fmin negative", [](FeatureOptions& o) { o.mel_fmin = -1.0; }},
      {"mel_fmax below fmin", [](FeatureOptions& o) { o.mel_fmax = 10.0; }},
      {"mel_fmax above Nyquist", [](FeatureOptions& o) { o.mel_fmax = 9000.0; }},
      {"f0_min zero", [](FeatureOptions& o) { o.f0_min = 0.0; }},
      {"f0_max below f0_min", [](FeatureOptions& o) { o.f0_max = 50.0; }},
      {"f0_max above rate/2", [](FeatureOptions& o) { o.f0_max = 9000.0; }},
      {"yin_threshold zero", [](FeatureOptions& o) { o.yin_threshold = 0.0; }},
      {"yin_threshold one", [](FeatureOptions& o) { o.yin_threshold = 1.0; }},
      {"start_time infinite", [](FeatureOptions& o) { o.start_time = INFINITY; }},
  };
  for (const auto& c : cases) {
    FeatureOptions options;
    c.change(options);
    EXPECT_THROW(extract_features(audio, options), orate::Error) << c.name;
    // Refused even for empty audio: a bad option is a bug whatever the input.
    EXPECT_THROW(extract_features(AudioBuffer{}, options), orate::Error) << c.name;
  }
  AudioBuffer no_rate = audio;
  no_rate.sample_rate = 0;
  EXPECT_THROW(extract_features(no_rate), orate::Error);
  // Edges of the documented ranges are accepted.
  FeatureOptions edge;
  edge.fps = 1000.0;
  edge.n_mels = 128;
  edge.n_mfcc = 128;
  edge.window_seconds = 0.005;
  edge.mel_fmax = 8000.0;
  EXPECT_NO_THROW(extract_features(audio, edge));
  edge = {};
  edge.n_mels = 8;
  edge.n_mfcc = 1;
  edge.window_seconds = 0.1;
  edge.fps = 1.0;
  EXPECT_NO_THROW(extract_features(audio, edge));
}

TEST(Features, RealSpeechHasPlausibleEvents) {
  const auto wav = orate::test::data_file("speech/tts-alignment-sample/tts.wav");
  if (wav.empty()) GTEST_SKIP() << "shared data not available";
  const auto audio = orate::audio::load_audio(wav);
  ASSERT_NEAR(audio.duration(), 9.26, 0.01);
  const auto f = extract_features(audio);

  // About 46 syllables in 9.3 s of fluent speech; onsets at least at most of the word starts.
  constexpr std::size_t kMinAccents = 10, kMaxAccents = 60;
  constexpr std::size_t kMinOnsets = 10, kMaxOnsets = 90;
  EXPECT_GE(f.accents.size(), kMinAccents);
  EXPECT_LE(f.accents.size(), kMaxAccents);
  EXPECT_GE(f.onsets.size(), kMinOnsets);
  EXPECT_LE(f.onsets.size(), kMaxOnsets);

  constexpr double kAccentMinGapSeconds = 0.12 - 1e-9;
  float strongest = 0.0f;
  for (std::size_t i = 0; i < f.accents.size(); ++i) {
    EXPECT_GE(f.accents[i].strength, 0.0f);
    EXPECT_LE(f.accents[i].strength, 1.0f);
    strongest = std::max(strongest, f.accents[i].strength);
    if (i > 0) {
      EXPECT_GE(f.accents[i].time - f.accents[i - 1].time, kAccentMinGapSeconds);
    }
  }
  EXPECT_FLOAT_EQ(strongest, 1.0f);
  for (std::size_t i = 1; i < f.onsets.size(); ++i) EXPECT_GT(f.onsets[i], f.onsets[i - 1]);

  // A female TTS voice: median F0 of voiced frames in a speaking range, a good share voiced.
  std::vector<float> voiced;
  for (float hz : f.f0) {
    if (hz > 0.0f) voiced.push_back(hz);
  }
  ASSERT_GT(voiced.size(), static_cast<std::size_t>(0.3 * f.frame_count));
  std::nth_element(voiced.begin(), voiced.begin() + voiced.size() / 2, voiced.end());
  const float median_f0 = voiced[voiced.size() / 2];
  EXPECT_GT(median_f0, 80.0f);
  EXPECT_LT(median_f0, 350.0f);
  for (float x : f.log_mel) ASSERT_TRUE(std::isfinite(x));
  for (float x : f.mfcc) ASSERT_TRUE(std::isfinite(x));
}
