// Loading the shared Ready Player Me avatar (GLB, 8k vertices, 67 morph targets, 17 JPEG/PNG
// textures): with texture decoding (what rendering needs) and without (what `avatar info` and
// retargeting need).
//   build/bench/bench_avatar   (finds the file through ORATE_DATA_DIR)
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "orate/avatar/avatar.hpp"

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

}  // namespace

BENCHMARK_MAIN();
