// Encoding speed of the MP4 writer (H.264 + AAC) at 1280x720, 30 fps: frames per second for each
// x264 preset, including RGBA to YUV conversion and muxing, for docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "orate/video/mp4_writer.hpp"

namespace {

// A moving, shaded frame: encodes like rendered content (smooth gradients and edges), not like
// noise (which no encoder handles at real-time speed) or a flat colour (which costs nothing).
std::vector<std::uint8_t> frame(int width, int height, int t) {
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(width) * height * 4);
  const double cx = width * (0.5 + 0.2 * std::sin(t * 0.05)), cy = height * 0.45;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      auto* p = &rgba[(static_cast<std::size_t>(y) * width + x) * 4];
      double d = std::hypot(x - cx, (y - cy) * 1.3) / (0.25 * height);
      double shade = d < 1.0 ? 0.9 - 0.4 * d * d : 0.2 + 0.1 * y / height;
      p[0] = static_cast<std::uint8_t>(255 * shade);
      p[1] = static_cast<std::uint8_t>(220 * shade);
      p[2] = static_cast<std::uint8_t>(200 * shade);
      p[3] = 255;
    }
  return rgba;
}

void BM_Encode720p(benchmark::State& state, const char* preset) {
  constexpr int kWidth = 1280, kHeight = 720, kFrames = 150;
  std::vector<std::vector<std::uint8_t>> frames;
  for (int i = 0; i < 30; ++i) frames.push_back(frame(kWidth, kHeight, i * 5));
  orate::audio::AudioBuffer speech;
  speech.samples.assign(static_cast<std::size_t>(kFrames / 30.0 * speech.sample_rate), 0.0f);
  for (std::size_t i = 0; i < speech.samples.size(); ++i)
    speech.samples[i] = 0.2f * static_cast<float>(std::sin(static_cast<double>(i) * 0.05));
  auto path = std::filesystem::temp_directory_path() / "orate_bench_video.mp4";
  for (auto _ : state) {
    orate::video::VideoOptions options;
    options.preset = preset;
    orate::video::Mp4Writer writer(path, options, &speech);
    for (int i = 0; i < kFrames; ++i) writer.write_frame(frames[i % frames.size()]);
    writer.finish();
  }
  std::filesystem::remove(path);
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(kFrames) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_Encode720p, ultrafast, "ultrafast")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Encode720p, veryfast, "veryfast")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
