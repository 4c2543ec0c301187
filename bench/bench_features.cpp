// Speed of the audio front end on ten minutes of input (the quality bar: all of animation at least
// 100x real time on 2 cores, so features must take well under a second for ten minutes).
//
//   ./build/bench/bench_features --benchmark_repetitions=3
#include <benchmark/benchmark.h>
#include <sndfile.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "orate/audio/audio.hpp"
#include "orate/audio/features.hpp"

namespace {

constexpr double kSeconds = 600.0;

// Speech-like: a harmonic source whose pitch glides around 140 Hz, gated into ~200 ms syllables
// with short pauses, plus a little noise (the unvoiced share).
std::vector<float> speech_like(int rate, double seconds) {
  std::vector<float> out(static_cast<std::size_t>(seconds * rate));
  std::mt19937 rng(1);
  std::normal_distribution<float> noise(0.0f, 0.01f);
  double phase = 0.0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double t = static_cast<double>(i) / rate;
    const double f0 = 140.0 * (1.0 + 0.15 * std::sin(2.0 * std::numbers::pi * 0.7 * t) +
                               0.05 * std::sin(2.0 * std::numbers::pi * 4.3 * t));
    phase += 2.0 * std::numbers::pi * f0 / rate;
    double voiced = 0.0;
    for (int h = 1; h <= 12; ++h) voiced += std::sin(h * phase) / h;
    const double syllable = std::fmod(t, 0.25) / 0.25;  // 4 syllables a second
    const double in_phrase = std::fmod(t, 3.0) < 2.5 ? 1.0 : 0.0;
    const double envelope = in_phrase * std::pow(std::sin(std::numbers::pi * syllable), 2.0);
    out[i] = static_cast<float>(0.25 * envelope * voiced) + noise(rng);
  }
  return out;
}

void BM_ExtractFeatures10Min(benchmark::State& state) {
  orate::audio::AudioBuffer audio;
  audio.samples = speech_like(orate::audio::kInternalSampleRate, kSeconds);
  orate::audio::FeatureOptions options;  // 30 fps
  std::size_t accents = 0;
  for (auto _ : state) {
    auto features = orate::audio::extract_features(audio, options);
    accents = features.accents.size();
    benchmark::DoNotOptimize(features);
  }
  state.counters["accents"] = static_cast<double>(accents);
  state.counters["x_realtime"] = benchmark::Counter(
      kSeconds * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ExtractFeatures10Min)->Unit(benchmark::kMillisecond)->UseRealTime();

std::filesystem::path stereo_44k_path() {
  return std::filesystem::temp_directory_path() /
         ("orate_bench_44k_stereo_" + std::to_string(getpid()) + ".wav");
}

// A ten-minute 44.1 kHz stereo 16-bit WAV, written once per process.
std::filesystem::path stereo_44k_file() {
  static const std::filesystem::path path = [] {
    auto p = stereo_44k_path();
    constexpr int kRate = 44100;
    const auto mono = speech_like(kRate, kSeconds);
    std::vector<float> interleaved(mono.size() * 2);
    for (std::size_t i = 0; i < mono.size(); ++i) {
      interleaved[2 * i] = mono[i];
      interleaved[2 * i + 1] = 0.8f * mono[i];
    }
    SF_INFO info{};
    info.samplerate = kRate;
    info.channels = 2;
    info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
    SNDFILE* file = sf_open(p.string().c_str(), SFM_WRITE, &info);
    if (!file) throw std::runtime_error(sf_strerror(nullptr));
    sf_writef_float(file, interleaved.data(), static_cast<sf_count_t>(mono.size()));
    sf_close(file);
    return p;
  }();
  return path;
}

void BM_LoadAudio44kStereo10Min(benchmark::State& state) {
  const auto path = stereo_44k_file();
  for (auto _ : state) {
    auto audio = orate::audio::load_audio(path);
    benchmark::DoNotOptimize(audio);
  }
  state.counters["x_realtime"] = benchmark::Counter(
      kSeconds * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LoadAudio44kStereo10Min)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Resample44kTo16k10Min(benchmark::State& state) {
  orate::audio::AudioBuffer audio;
  audio.sample_rate = 44100;
  audio.samples = speech_like(audio.sample_rate, kSeconds);
  for (auto _ : state) {
    auto out = orate::audio::resample(audio, orate::audio::kInternalSampleRate);
    benchmark::DoNotOptimize(out);
  }
  state.counters["x_realtime"] = benchmark::Counter(
      kSeconds * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Resample44kTo16k10Min)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  std::filesystem::remove(stereo_44k_path(), ec);
  return 0;
}
