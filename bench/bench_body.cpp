// Motion database build for 10 minutes of 30 fps mocap (goal: under 10 s on 2 cores).
//   build/bench/bench_body   (finds the mocap through ORATE_DATA_DIR)
// The set: the Bandai gestures (81 takes, 6.9 min) plus three links to the ZEGGS take (3 x 68.8 s),
// 10.4 min in all, linked (not copied) into a temporary folder.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "orate/body/build.hpp"

namespace fs = std::filesystem;

static void BM_BuildMotionDatabase10Minutes(benchmark::State& state) {
  const fs::path data = ORATE_DATA_DIR "/mocap";
  const fs::path zeggs = data / "zeggs" / "067_Speech_2_x_1_0.bvh";
  if (!fs::exists(zeggs) || !fs::exists(data / "bandai")) {
    state.SkipWithError("shared mocap not available");
    return;
  }
  const fs::path dir = fs::temp_directory_path() / "orate_bench_body";
  fs::remove_all(dir);
  fs::create_directories(dir / "zeggs");
  for (int copy = 0; copy < 3; ++copy)
    fs::create_symlink(zeggs, dir / "zeggs" / ("take_" + std::to_string(copy) + ".bvh"));
  fs::create_directory_symlink(data / "bandai", dir / "bandai");
  orate::body::BuildOptions options;
  options.annotations = ORATE_SOURCE_DIR "/tests/data/motion-db/bandai.annotations.json";
  options.skeleton_source = "zeggs/take_0.bvh";
  double minutes = 0.0;
  for (auto _ : state) {
    const auto db = orate::body::build_motion_database(dir, options);
    minutes = static_cast<double>(db.frames.size()) / db.frame_rate / 60.0;
    benchmark::DoNotOptimize(db.edges.data());
  }
  state.counters["minutes"] = minutes;
  fs::remove_all(dir);
}
BENCHMARK(BM_BuildMotionDatabase10Minutes)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

BENCHMARK_MAIN();
