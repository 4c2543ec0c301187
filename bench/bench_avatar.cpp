// Loading the shared Ready Player Me avatar (GLB, 8k vertices, 67 morph targets, 17 JPEG/PNG
// textures): with texture decoding (what rendering needs) and without (what `avatar info` and
// retargeting need); and posing it for one frame (node transforms, morph targets, skinning of
// every vertex), what the renderer does per video frame.
//   build/bench/bench_avatar   (finds the file through ORATE_DATA_DIR)
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "orate/avatar/avatar.hpp"
#include "orate/avatar/posing.hpp"

namespace {

std::filesystem::path avatar_path() {
  const char* env = std::getenv("ORATE_DATA_DIR");
  std::filesystem::path dir = env && *env ? env : ORATE_DATA_DIR;
  return dir / "avatars" / "brunette-t.glb";
}

void load(benchmark::State& state, bool decode_textures) {
  auto path = avatar_path();
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("shared data not available");
    return;
  }
  for (auto _ : state) {
    auto avatar = orate::avatar::load_avatar(path, {.decode_textures = decode_textures});
    benchmark::DoNotOptimize(avatar.meshes.data());
  }
}

void BM_LoadAvatar(benchmark::State& state) { load(state, true); }
void BM_LoadAvatarNoTextures(benchmark::State& state) { load(state, false); }
BENCHMARK(BM_LoadAvatar)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LoadAvatarNoTextures)->Unit(benchmark::kMillisecond);

// One frame with every morph target at 0.5 and every node turned a little.
void BM_PoseAvatarFrame(benchmark::State& state) {
  auto path = avatar_path();
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("shared data not available");
    return;
  }
  const auto avatar = orate::avatar::load_avatar(path, {.decode_textures = false});
  orate::avatar::AvatarAnimation animation;
  animation.frames = 1;
  for (int n = 0; n < static_cast<int>(avatar.nodes.size()); ++n)
    animation.nodes.push_back({n, {avatar.nodes[static_cast<std::size_t>(n)].rotation *
                                   orate::avatar::Quat(Eigen::AngleAxisf(0.05f, orate::avatar::Vec3::UnitX()))},
                               {}});
  for (const auto& mesh : avatar.meshes)
    if (!mesh.target_names.empty())
      animation.weights.push_back({mesh.node, static_cast<int>(mesh.target_names.size()),
                                   std::vector<float>(mesh.target_names.size(), 0.5f)});
  std::vector<orate::avatar::PosedMesh> posed;
  for (auto _ : state) {
    orate::avatar::pose_meshes(avatar, orate::avatar::frame_of(avatar, animation, 0), posed);
    benchmark::DoNotOptimize(posed.data());
  }
  state.counters["vertices"] = static_cast<double>(avatar.vertex_count());
}
BENCHMARK(BM_PoseAvatarFrame)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
