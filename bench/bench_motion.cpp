// Speed of the motion module on the ZEGGS take (75 joints, 2065 frames at 30 fps = 69 s):
// BVH read and write, forward kinematics over every frame, motion strength. The body stage reads
// and measures every take of a motion database, so these bound its build time.
//
//   ./build/bench/bench_motion --benchmark_repetitions=3
//   ORATE_DATA_DIR=/path/to/shared/data ./build/bench/bench_motion
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "orate/motion/analysis.hpp"
#include "orate/motion/bone_map.hpp"
#include "orate/motion/bvh.hpp"

namespace {

using namespace orate::motion;

std::filesystem::path zeggs_path() {
  const char* env = std::getenv("ORATE_DATA_DIR");
  const std::filesystem::path root = env && *env ? env : ORATE_DATA_DIR;
  return root / "mocap/zeggs/067_Speech_2_x_1_0.bvh";
}

const Clip& zeggs() {
  static const Clip clip = read_bvh(zeggs_path());
  return clip;
}

bool have_data(benchmark::State& state) {
  if (std::filesystem::exists(zeggs_path())) return true;
  state.SkipWithError("ZEGGS take not found: set ORATE_DATA_DIR");
  return false;
}

void report_frames(benchmark::State& state, const Clip& clip) {
  state.SetItemsProcessed(state.iterations() * clip.frame_count());
  state.counters["frames"] = clip.frame_count();
  state.counters["joints"] = clip.skeleton.size();
  // Seconds of motion handled per second of work.
  state.counters["x_realtime"] = benchmark::Counter(
      clip.duration() * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_ReadBvh(benchmark::State& state) {
  if (!have_data(state)) return;
  const auto path = zeggs_path();
  for (auto _ : state) {
    Clip clip = read_bvh(path);
    benchmark::DoNotOptimize(clip.frames.data());
  }
  report_frames(state, zeggs());
  state.SetBytesProcessed(state.iterations() *
                          static_cast<std::int64_t>(std::filesystem::file_size(path)));
}
BENCHMARK(BM_ReadBvh)->Unit(benchmark::kMillisecond);

void BM_FormatBvh(benchmark::State& state) {
  if (!have_data(state)) return;
  const Clip& clip = zeggs();
  for (auto _ : state) {
    std::string text = format_bvh(clip);
    benchmark::DoNotOptimize(text.data());
  }
  report_frames(state, clip);
}
BENCHMARK(BM_FormatBvh)->Unit(benchmark::kMillisecond);

void BM_ForwardKinematicsAllFrames(benchmark::State& state) {
  if (!have_data(state)) return;
  const Clip& clip = zeggs();
  std::vector<Transform> world;
  for (auto _ : state) {
    for (const Pose& pose : clip.frames) {
      forward_kinematics(clip.skeleton, pose, world);
      benchmark::DoNotOptimize(world.data());
    }
  }
  report_frames(state, clip);
}
BENCHMARK(BM_ForwardKinematicsAllFrames)->Unit(benchmark::kMillisecond);

void BM_MotionStrength(benchmark::State& state) {
  if (!have_data(state)) return;
  const Clip& clip = zeggs();
  const BoneMap bones = map_bones(clip.skeleton);
  const auto space = state.range(0) == 0 ? TrajectorySpace::world : TrajectorySpace::heading;
  for (auto _ : state) {
    std::vector<double> strength = motion_strength(clip, bones, {.space = space});
    benchmark::DoNotOptimize(strength.data());
  }
  report_frames(state, clip);
  state.SetLabel(space == TrajectorySpace::world ? "world" : "heading");
}
BENCHMARK(BM_MotionStrength)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
