// Decoding, resampling and writing audio: formats, rates, channel counts and broken inputs.
#include <gtest/gtest.h>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "orate/audio/audio.hpp"
#include "orate/core/error.hpp"
#include "test_data.hpp"

namespace fs = std::filesystem;
using orate::audio::AudioBuffer;
using orate::audio::kInternalSampleRate;
using orate::audio::load_audio;
using orate::audio::resample;
using orate::audio::write_wav;

namespace {

// One 16-bit quantisation step.
constexpr float kPcm16Step = 1.0f / 32768.0f;
// Lossless round trips (16-bit PCM) are exact to a quantisation step or two.
constexpr float kPcm16Tolerance = 2.0f * kPcm16Step;
// A resampled file's length is pinned to round(frames * ratio): exact to a sample.
constexpr double kSampleDurationTolerance = 1.0 / kInternalSampleRate;
// Lossy codecs (Vorbis, MP3, Opus) may add priming and padding frames.
constexpr double kLossyDurationTolerance = 0.06;
// RMS after resampling a tone well inside the pass band, relative.
constexpr double kResampledRmsTolerance = 0.01;
// Lossy codecs change levels slightly.
constexpr double kLossyRmsTolerance = 0.1;

constexpr double kToneHz = 440.0;
constexpr double kToneAmplitude = 0.5;

std::vector<float> tone(int rate, double seconds, double hz = kToneHz,
                        double amplitude = kToneAmplitude) {
  std::vector<float> samples(static_cast<std::size_t>(std::llround(seconds * rate)));
  for (std::size_t i = 0; i < samples.size(); ++i)
    samples[i] = static_cast<float>(
        amplitude * std::sin(2.0 * std::numbers::pi * hz * static_cast<double>(i) / rate));
  return samples;
}

double rms(const std::vector<float>& samples, std::size_t skip = 0) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = skip; i + skip < samples.size(); ++i, ++count)
    sum += samples[i] * samples[i];
  return count ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
}

bool can_write(int format, int rate, int channels) {
  SF_INFO info{};
  info.format = format;
  info.samplerate = rate;
  info.channels = channels;
  return sf_format_check(&info) != 0;
}

// Writes interleaved samples with libsndfile directly, independent of the code under test.
void write_with_sndfile(const fs::path& path, int format, int rate, int channels,
                        const std::vector<float>& interleaved) {
  SF_INFO info{};
  info.format = format;
  info.samplerate = rate;
  info.channels = channels;
  SNDFILE* file = sf_open(path.string().c_str(), SFM_WRITE, &info);
  ASSERT_NE(file, nullptr) << path << ": " << sf_strerror(nullptr);
  const auto frames = static_cast<sf_count_t>(interleaved.size() / channels);
  EXPECT_EQ(sf_writef_float(file, interleaved.data(), frames), frames);
  sf_close(file);
}

std::vector<float> interleave_same(const std::vector<float>& mono, int channels) {
  std::vector<float> out;
  out.reserve(mono.size() * channels);
  for (float x : mono)
    for (int c = 0; c < channels; ++c) out.push_back(x);
  return out;
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream stream(path, std::ios::binary);
  stream.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string read_bytes(const fs::path& path) {
  std::ifstream stream(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>()};
}

// Expects load_audio to throw orate::Error with the path and `fragment` in a one-line message.
void expect_load_error(const fs::path& path, const std::string& fragment) {
  try {
    load_audio(path);
    FAIL() << path << ": expected orate::Error";
  } catch (const orate::Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find(fragment), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

}  // namespace

struct RateCase {
  int rate;
  int channels;
};

class RoundTripRate : public ::testing::TestWithParam<RateCase> {};

TEST_P(RoundTripRate, LoadsAtInternalRateWithExactDuration) {
  const auto [rate, channels] = GetParam();
  constexpr double kSeconds = 1.5;
  const auto dir = orate::test::temp_dir("audio_roundtrip_" + std::to_string(rate));
  const auto path = dir / "tone.wav";
  write_with_sndfile(path, SF_FORMAT_WAV | SF_FORMAT_PCM_16, rate, channels,
                     interleave_same(tone(rate, kSeconds), channels));

  const AudioBuffer loaded = load_audio(path);
  EXPECT_EQ(loaded.sample_rate, kInternalSampleRate);
  EXPECT_NEAR(loaded.duration(), kSeconds, kSampleDurationTolerance);
  // Skip the filter's edges; the tone is far inside every pass band.
  EXPECT_NEAR(rms(loaded.samples, 400), kToneAmplitude / std::numbers::sqrt2,
              kResampledRmsTolerance * kToneAmplitude);

  // write_wav -> load at the source rate gives the same samples back.
  const auto copy = dir / "copy.wav";
  write_wav(copy, resample(loaded, rate));
  const AudioBuffer again = load_audio(copy, rate);
  EXPECT_EQ(again.sample_rate, rate);
  EXPECT_NEAR(again.duration(), kSeconds, 1.0 / rate);
}

INSTANTIATE_TEST_SUITE_P(Rates, RoundTripRate,
                         ::testing::Values(RateCase{8000, 1}, RateCase{16000, 1},
                                           RateCase{44100, 2}, RateCase{96000, 2}),
                         [](const auto& test_info) {
                           return std::to_string(test_info.param.rate) + "Hz_" +
                                  std::to_string(test_info.param.channels) + "ch";
                         });

TEST(LoadAudio, MixesChannelsByAveraging) {
  const auto dir = orate::test::temp_dir("audio_mix");
  const auto path = dir / "left_only.wav";
  constexpr int kRate = 16000;
  const auto left = tone(kRate, 0.5);
  std::vector<float> interleaved;
  for (float x : left) {
    interleaved.push_back(x);
    interleaved.push_back(0.0f);
  }
  write_with_sndfile(path, SF_FORMAT_WAV | SF_FORMAT_PCM_16, kRate, 2, interleaved);
  const auto loaded = load_audio(path);
  ASSERT_EQ(loaded.samples.size(), left.size());
  for (std::size_t i = 0; i < left.size(); ++i)
    ASSERT_NEAR(loaded.samples[i], 0.5f * left[i], kPcm16Tolerance) << i;
}

TEST(WriteWav, RoundTripsAt16BitPrecision) {
  const auto dir = orate::test::temp_dir("audio_write");
  AudioBuffer audio;
  audio.samples = tone(kInternalSampleRate, 0.25);
  write_wav(dir / "out.wav", audio);
  const auto loaded = load_audio(dir / "out.wav");
  ASSERT_EQ(loaded.samples.size(), audio.samples.size());
  for (std::size_t i = 0; i < audio.samples.size(); ++i)
    ASSERT_NEAR(loaded.samples[i], audio.samples[i], kPcm16Tolerance) << i;

  SF_INFO info{};
  SNDFILE* file = sf_open((dir / "out.wav").string().c_str(), SFM_READ, &info);
  ASSERT_NE(file, nullptr);
  EXPECT_EQ(info.format, SF_FORMAT_WAV | SF_FORMAT_PCM_16);
  EXPECT_EQ(info.channels, 1);
  sf_close(file);
}

TEST(WriteWav, ClipsAndZeroesNonFinite) {
  const auto dir = orate::test::temp_dir("audio_write_clip");
  AudioBuffer audio;
  audio.samples = {1.5f, -3.0f, std::numeric_limits<float>::quiet_NaN(),
                   std::numeric_limits<float>::infinity(), 0.25f};
  write_wav(dir / "clip.wav", audio);
  const auto loaded = load_audio(dir / "clip.wav");
  ASSERT_EQ(loaded.samples.size(), audio.samples.size());
  EXPECT_NEAR(loaded.samples[0], 1.0f, kPcm16Tolerance);
  EXPECT_NEAR(loaded.samples[1], -1.0f, kPcm16Tolerance);
  EXPECT_EQ(loaded.samples[2], 0.0f);
  // +inf is not finite: it becomes silence, not full scale.
  EXPECT_EQ(loaded.samples[3], 0.0f);
  EXPECT_NEAR(loaded.samples[4], 0.25f, kPcm16Tolerance);
}

TEST(WriteWav, RefusesBadRateAndLeavesNoFile) {
  const auto dir = orate::test::temp_dir("audio_write_bad");
  AudioBuffer audio;
  audio.samples = {0.0f, 0.1f};
  audio.sample_rate = 0;
  EXPECT_THROW(write_wav(dir / "bad.wav", audio), orate::Error);
  EXPECT_TRUE(fs::is_empty(dir));
  audio.sample_rate = kInternalSampleRate;
  EXPECT_THROW(write_wav(dir / "no_such_folder" / "x.wav", audio), orate::Error);
  EXPECT_TRUE(fs::is_empty(dir));
}

struct FormatCase {
  const char* name;
  const char* extension;
  int format;
  int rate;
  bool lossy;
};

class LoadFormat : public ::testing::TestWithParam<FormatCase> {};

TEST_P(LoadFormat, DecodesWithRightDurationAndLevel) {
  const auto& c = GetParam();
  if (!can_write(c.format, c.rate, 2)) GTEST_SKIP() << "this libsndfile cannot write " << c.name;
  constexpr double kSeconds = 2.0;
  const auto dir = orate::test::temp_dir(std::string("audio_format_") + c.name);
  const auto path = dir / (std::string("tone.") + c.extension);
  write_with_sndfile(path, c.format, c.rate, 2, interleave_same(tone(c.rate, kSeconds), 2));
  const auto loaded = load_audio(path);
  EXPECT_EQ(loaded.sample_rate, kInternalSampleRate);
  EXPECT_NEAR(loaded.duration(), kSeconds,
              c.lossy ? kLossyDurationTolerance : kSampleDurationTolerance);
  const double expected_rms = kToneAmplitude / std::numbers::sqrt2;
  EXPECT_NEAR(rms(loaded.samples, 1600), expected_rms,
              (c.lossy ? kLossyRmsTolerance : kResampledRmsTolerance) * expected_rms);
}

INSTANTIATE_TEST_SUITE_P(
    Formats, LoadFormat,
    ::testing::Values(
        FormatCase{"flac", "flac", SF_FORMAT_FLAC | SF_FORMAT_PCM_16, 44100, false},
        FormatCase{"ogg_vorbis", "ogg", SF_FORMAT_OGG | SF_FORMAT_VORBIS, 44100, true},
        FormatCase{"ogg_opus", "opus", SF_FORMAT_OGG | SF_FORMAT_OPUS, 48000, true},
        FormatCase{"mp3", "mp3", SF_FORMAT_MPEG | SF_FORMAT_MPEG_LAYER_III, 44100, true},
        FormatCase{"wav_float", "wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 22050, false},
        FormatCase{"wav_24bit", "wav", SF_FORMAT_WAV | SF_FORMAT_PCM_24, 48000, false}),
    [](const auto& test_info) { return std::string(test_info.param.name); });

TEST(LoadAudio, ClippedAudioLoads) {
  const auto dir = orate::test::temp_dir("audio_clipped");
  constexpr int kRate = 16000;
  // A tone driven to twice full scale: a 16-bit file saturates, a float file keeps the excess.
  const auto hot = tone(kRate, 0.5, kToneHz, 2.0);
  auto saturated = hot;
  for (float& x : saturated) x = std::clamp(x, -1.0f, 1.0f);
  write_with_sndfile(dir / "clipped16.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, kRate, 1, saturated);
  write_with_sndfile(dir / "hot_float.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, kRate, 1, hot);
  const auto clipped = load_audio(dir / "clipped16.wav");
  ASSERT_EQ(clipped.samples.size(), hot.size());
  float peak = 0.0f;
  for (float x : clipped.samples) peak = std::max(peak, std::abs(x));
  EXPECT_NEAR(peak, 1.0f, kPcm16Tolerance);
  const auto hot_loaded = load_audio(dir / "hot_float.wav");
  ASSERT_EQ(hot_loaded.samples.size(), hot.size());
  for (std::size_t i = 0; i < hot.size(); ++i) ASSERT_FLOAT_EQ(hot_loaded.samples[i], hot[i]);
}

TEST(LoadAudio, NonFiniteSamplesBecomeZero) {
  const auto dir = orate::test::temp_dir("audio_nonfinite");
  constexpr int kRate = 16000;
  auto samples = tone(kRate, 0.5);
  samples[100] = std::numeric_limits<float>::quiet_NaN();
  samples[200] = std::numeric_limits<float>::infinity();
  samples[300] = -std::numeric_limits<float>::infinity();
  write_with_sndfile(dir / "nan.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, kRate, 1, samples);
  const auto native = load_audio(dir / "nan.wav");
  ASSERT_EQ(native.samples.size(), samples.size());
  EXPECT_EQ(native.samples[100], 0.0f);
  EXPECT_EQ(native.samples[200], 0.0f);
  EXPECT_EQ(native.samples[300], 0.0f);
  EXPECT_FLOAT_EQ(native.samples[101], samples[101]);
  // Through the resampler one bad sample must not poison the rest.
  const auto resampled = load_audio(dir / "nan.wav", 8000);
  for (float x : resampled.samples) ASSERT_TRUE(std::isfinite(x));
  EXPECT_GT(rms(resampled.samples, 400), 0.3);
}

// A WAV whose header promises more data than the file holds loads the frames that are there
// (libsndfile's behaviour, and what players do), with a warning logged; a header cut short is an
// error.
TEST(LoadAudio, TruncatedWavLoadsWhatIsThere) {
  const auto dir = orate::test::temp_dir("audio_truncated");
  constexpr int kRate = 16000;
  const auto full = dir / "full.wav";
  write_with_sndfile(full, SF_FORMAT_WAV | SF_FORMAT_PCM_16, kRate, 1, tone(kRate, 1.0));
  const std::string bytes = read_bytes(full);
  constexpr std::size_t kWavHeaderBytes = 44;
  ASSERT_EQ(bytes.size(), kWavHeaderBytes + 2 * kRate);

  const auto half = dir / "half.wav";
  write_bytes(half, bytes.substr(0, kWavHeaderBytes + kRate));  // half the data
  const auto loaded = load_audio(half);
  EXPECT_NEAR(loaded.duration(), 0.5, kSampleDurationTolerance);

  const auto header_only = dir / "header_cut.wav";
  write_bytes(header_only, bytes.substr(0, 20));
  expect_load_error(header_only, "cannot decode audio");
}

TEST(LoadAudio, BrokenInputsFailNamingTheFile) {
  const auto dir = orate::test::temp_dir("audio_broken");

  const auto empty = dir / "empty.wav";
  write_bytes(empty, "");
  expect_load_error(empty, "empty");

  // A valid header with no sample frames.
  const auto no_frames = dir / "no_frames.wav";
  write_with_sndfile(no_frames, SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 1, {});
  expect_load_error(no_frames, "no audio frames");

  const auto noise = dir / "random.wav";
  std::mt19937 rng(7);
  std::string random_bytes(4096, '\0');
  for (char& c : random_bytes) c = static_cast<char>(rng() & 0xff);
  write_bytes(noise, random_bytes);
  expect_load_error(noise, "cannot decode audio");

  const auto text = dir / "notes.mp3";
  write_bytes(text, "this is not audio at all, just some text pretending to be an mp3\n");
  expect_load_error(text, "cannot decode audio");

  expect_load_error(dir / "missing.wav", "not found");
  expect_load_error(dir, "directory");
}

TEST(LoadAudio, RefusesInputLongerThanTheLimit) {
  // A 2 Hz "recording" just over the limit is a few kilobytes.
  const auto dir = orate::test::temp_dir("audio_too_long");
  constexpr int kRate = 2;
  if (!can_write(SF_FORMAT_WAV | SF_FORMAT_PCM_16, kRate, 1))
    GTEST_SKIP() << "libsndfile refuses a 2 Hz WAV";
  const auto frames = static_cast<std::size_t>(orate::audio::kMaxInputSeconds * kRate) + 10;
  write_with_sndfile(dir / "long.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, kRate, 1,
                     std::vector<float>(frames, 0.0f));
  expect_load_error(dir / "long.wav", "limit");
}

TEST(LoadAudio, RefusesBadTargetRate) {
  const auto dir = orate::test::temp_dir("audio_bad_target");
  write_with_sndfile(dir / "a.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 1, tone(16000, 0.1));
  EXPECT_THROW(load_audio(dir / "a.wav", 0), orate::Error);
}

TEST(Resample, KeepsToneAndLength) {
  constexpr int kFrom = 48000;
  constexpr int kTo = 16000;
  constexpr double kHz = 1000.0;
  AudioBuffer audio;
  audio.sample_rate = kFrom;
  audio.samples = tone(kFrom, 1.0, kHz);
  const auto out = resample(audio, kTo);
  EXPECT_EQ(out.sample_rate, kTo);
  ASSERT_EQ(out.samples.size(), static_cast<std::size_t>(kTo));
  EXPECT_NEAR(rms(out.samples, 200), kToneAmplitude / std::numbers::sqrt2,
              kResampledRmsTolerance * kToneAmplitude);
  // Rising zero crossings count the cycles: 1000 in one second.
  int crossings = 0;
  for (std::size_t i = 1; i < out.samples.size(); ++i)
    if (out.samples[i - 1] < 0.0f && out.samples[i] >= 0.0f) ++crossings;
  EXPECT_NEAR(crossings, 1000, 2);
  // Aligned in time: the resampled tone matches the tone generated at the target rate.
  const auto reference = tone(kTo, 1.0, kHz);
  for (std::size_t i = 200; i + 200 < reference.size(); ++i)
    ASSERT_NEAR(out.samples[i], reference[i], 0.01) << i;
}

TEST(Resample, SameRateEmptyAndInvalid) {
  AudioBuffer audio;
  audio.samples = {0.1f, 0.2f, 0.3f};
  const auto same = resample(audio, kInternalSampleRate);
  EXPECT_EQ(same.samples, audio.samples);

  AudioBuffer empty;
  const auto empty_out = resample(empty, 8000);
  EXPECT_TRUE(empty_out.samples.empty());
  EXPECT_EQ(empty_out.sample_rate, 8000);

  EXPECT_THROW(resample(audio, 0), orate::Error);
  EXPECT_THROW(resample(audio, -16000), orate::Error);
  AudioBuffer no_rate;
  no_rate.sample_rate = 0;
  no_rate.samples = {0.0f};
  EXPECT_THROW(resample(no_rate, 16000), orate::Error);
  EXPECT_THROW(resample(audio, kInternalSampleRate * 1000), orate::Error);  // ratio beyond 256
}
