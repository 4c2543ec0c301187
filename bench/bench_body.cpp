// Motion database build for 10 minutes of 30 fps mocap (goal: under 10 s on 2 cores).
//   build/bench/bench_body   (finds the mocap through ORATE_DATA_DIR)
// The set: the Bandai gestures (81 takes, 6.9 min) plus three links to the ZEGGS take (3 x 68.8 s),
// 10.4 min in all, linked (not copied) into a temporary folder.
// Retrieval for 60 s of speech (goal, with synthesis: under 200 ms): on a synthetic 150-node
// graph (always), and on the ZEGGS + Bandai database (when the mocap is there).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "orate/body/build.hpp"
#include "orate/body/retrieval.hpp"
#include "orate/body/synthesis.hpp"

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

namespace {

// A graph shaped like a real one: `count` nodes of 0.5-2.5 s cut from takes of 8 nodes, every
// fifth take's second node a semantic gesture, about a tenth of all transitions as edges.
orate::body::MotionDatabase synthetic_database(int count) {
  using namespace orate::body;
  MotionDatabase db;
  db.frame_rate = 30.0;
  db.report.sigma = 0.1;
  std::mt19937 random(4);
  std::uniform_int_distribution<int> length(15, 75), other(0, count - 1);
  std::uniform_real_distribution<float> cost(0.0f, 0.1f);
  constexpr int kNodesPerTake = 8;
  int frame = 0;
  for (int n = 0; n < count; ++n) {
    if (n % kNodesPerTake == 0) db.takes.push_back({"take", {}, 30.0, frame, 0});
    MotionTake& take = db.takes.back();
    MotionNode node;
    node.take = static_cast<int>(db.takes.size()) - 1;
    node.first_frame = take.frame_count;
    node.end_frame = node.first_frame + length(random);
    if (n % (5 * kNodesPerTake) == 1)
      node.kind = static_cast<orate::text::SemanticKind>((n / 5) % 24);
    float peak = 0.0f;
    for (int f = 0; f < node.frame_count(); ++f) {
      const auto value = static_cast<float>(1.0 + std::sin(f * 0.3 + n));
      db.strength.push_back(value);
      node.mean_strength += value / static_cast<float>(node.frame_count());
      if (value > peak) {
        peak = value;
        node.stroke_frame = f;
      }
    }
    node.peak_strength = peak;
    take.frame_count = node.end_frame;
    frame += node.frame_count();
    db.nodes.push_back(node);
  }
  for (int n = 0; n < count; ++n) {
    std::vector<int> targets;
    if (n + 1 < count && db.nodes[static_cast<std::size_t>(n + 1)].take ==
                             db.nodes[static_cast<std::size_t>(n)].take)
      targets.push_back(n + 1);
    while (static_cast<int>(targets.size()) < count / 10) {
      const int to = other(random);
      if (to != n && std::find(targets.begin(), targets.end(), to) == targets.end()) targets.push_back(to);
    }
    std::sort(targets.begin(), targets.end());
    for (const int to : targets) db.edges.push_back({n, to, to == n + 1 ? 0.0f : cost(random)});
  }
  db.edge_offsets.assign(static_cast<std::size_t>(count) + 1, 0);
  for (const MotionEdge& e : db.edges) ++db.edge_offsets[static_cast<std::size_t>(e.from) + 1];
  for (int n = 0; n < count; ++n)
    db.edge_offsets[static_cast<std::size_t>(n) + 1] += db.edge_offsets[static_cast<std::size_t>(n)];
  return db;
}

// 60 s of speech: syllable pulses at 4 Hz (an onset each) with accents every 2 s and a 0.75 s
// pause every 5 s, eight semantic cues.
orate::body::RetrievalInput speech_60s(const orate::body::MotionDatabase& db) {
  orate::body::RetrievalInput input;
  input.duration_seconds = 60.0;
  const auto frames = static_cast<int>(std::lround(60.0 * db.frame_rate));
  const auto pausing = [](double t) { return std::fmod(t, 5.0) >= 4.25; };
  for (int f = 0; f < frames; ++f) {
    const double t = f / db.frame_rate;
    input.onset_envelope.push_back(
        pausing(t) ? 0.0f
                   : static_cast<float>(std::exp(-8.0 * std::fmod(t * 4.0, 1.0)) *
                                        (std::fmod(t, 2.0) < 0.25 ? 2.0 : 1.0)));
  }
  for (double t = 0.0; t < 60.0; t += 0.25)
    if (!pausing(t)) input.onsets.push_back(t);
  std::vector<orate::text::SemanticKind> kinds;
  for (const auto& node : db.nodes)
    if (node.kind) kinds.push_back(*node.kind);
  if (kinds.empty()) kinds.push_back(orate::text::SemanticKind::emphasis);
  for (std::size_t i = 0; i < 8; ++i)
    input.cues.push_back({kinds[i % kinds.size()], 3.0 + 7.0 * static_cast<double>(i), i, 1});
  return input;
}

void run_retrieval(benchmark::State& state, const orate::body::MotionDatabase& db) {
  const auto input = speech_60s(db);
  orate::body::RetrievalOptions options;
  std::size_t slots = 0;
  for (auto _ : state) {
    ++options.seed;
    const auto plan = orate::body::retrieve_motion(db, input, options);
    slots = plan.nodes.size();
    benchmark::DoNotOptimize(plan.nodes.data());
  }
  state.counters["nodes"] = static_cast<double>(db.nodes.size());
  state.counters["edges"] = static_cast<double>(db.edges.size());
  state.counters["slots"] = static_cast<double>(slots);
}

}  // namespace

static void BM_Retrieve60sSynthetic150Nodes(benchmark::State& state) {
  run_retrieval(state, synthetic_database(150));
}
BENCHMARK(BM_Retrieve60sSynthetic150Nodes)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

static void BM_Retrieve60sZeggsBandai(benchmark::State& state) {
  const fs::path data = ORATE_DATA_DIR "/mocap";
  if (!fs::exists(data / "zeggs") || !fs::exists(data / "bandai")) {
    state.SkipWithError("shared mocap not available");
    return;
  }
  orate::body::BuildOptions options;
  options.annotations = ORATE_SOURCE_DIR "/tests/data/motion-db/bandai.annotations.json";
  options.skeleton_source = "zeggs/067_Speech_2_x_1_0.bvh";
  // Built once: the benchmark function runs several times while it sizes the iteration count.
  static const orate::body::MotionDatabase db = orate::body::build_motion_database(data, options);
  run_retrieval(state, db);
}
BENCHMARK(BM_Retrieve60sZeggsBandai)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

// Retrieval + synthesis (time warp, root-aligned blends, foot locking) of 60 s of speech on the
// ZEGGS + Bandai database at its 30 fps (goal: under 200 ms together).
static void BM_RetrieveAndSynthesize60sZeggsBandai(benchmark::State& state) {
  const fs::path data = ORATE_DATA_DIR "/mocap";
  if (!fs::exists(data / "zeggs") || !fs::exists(data / "bandai")) {
    state.SkipWithError("shared mocap not available");
    return;
  }
  orate::body::BuildOptions build;
  build.annotations = ORATE_SOURCE_DIR "/tests/data/motion-db/bandai.annotations.json";
  build.skeleton_source = "zeggs/067_Speech_2_x_1_0.bvh";
  static const orate::body::MotionDatabase db = orate::body::build_motion_database(data, build);
  const auto input = speech_60s(db);
  orate::body::RetrievalOptions options;
  int frames = 0;
  for (auto _ : state) {
    ++options.seed;
    const auto plan = orate::body::retrieve_motion(db, input, options);
    const auto clip = orate::body::synthesize_motion(db, plan);
    frames = clip.frame_count();
    benchmark::DoNotOptimize(clip.frames.data());
  }
  state.counters["frames"] = frames;
  state.counters["joints"] = db.skeleton.size();
}
BENCHMARK(BM_RetrieveAndSynthesize60sZeggsBandai)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

BENCHMARK_MAIN();
