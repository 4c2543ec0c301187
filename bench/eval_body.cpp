// Body acceptance figures (issue 4), printed as Markdown tables:
// 1. Rhythm on the ZEGGS take, half against half: the database is built from one half of the take
//    plus the Bandai gestures, motion is made for the audio of the other half (speech only, no
//    text: recognised, as orate animate --audio does, through pipeline::analyze and
//    pipeline::animate_body with their defaults), both ways round. Reported beside the real mocap of that half on the same audio (the
//    human reference), a random walk through the same graph, and the synthesised motion played
//    against the audio reversed in time. Also roughness, foot skating and diversity (two seeds).
// 2. Semantic coverage on sentences whose gesture kinds the ZEGGS + Bandai database has.
//
//   build/bench/eval_body [--data DIR] [--seeds 3] [--lambda-r 1] [--temperature 0.1]
//   build/bench/eval_body --builtin [--seeds 6]   (coverage with the built-in gesture library:
//       issue 4's sentences and issue 8's acceptance paragraph, bench/eval_body_paragraph.txt)
//   ... --tags   (per tag of the first seed, on stderr: covered or missed, and what played at its
//   stroke); --first-seed K: seeds K.. instead of 0..
//   build/bench/eval_body --builtin --text T [--first-seed K --seeds 1] [--plan-out F]: one text,
//       and the last seed's plan JSON in F, as `orate animate --seed K` writes it in its "body"
//       (tests/cli/test_bench_agreement.sh checks that the two agree)
//   build/bench/eval_body --builtin --audio WAV [--first-seed K --seeds 1] [--plan-out F]: one
//       speech alone, as `orate animate --audio WAV --seed K` (checked by the same test)
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "orate/audio/audio.hpp"
#include "orate/audio/features.hpp"
#include "orate/body/build.hpp"
#include "orate/body/evaluate.hpp"
#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/core/log.hpp"
#include "orate/core/strings.hpp"
#include "orate/motion/bvh.hpp"
#include "orate/motion/clip.hpp"
#include "orate/pipeline/analyze.hpp"
#include "orate/pipeline/body.hpp"
#include "orate/pipeline/body_eval.hpp"
#include "orate/pipeline/default_motion_database.hpp"

namespace fs = std::filesystem;
using namespace orate;

namespace {

constexpr std::size_t kMaxParagraphBytes = std::size_t{1} << 20;

struct Settings {
  fs::path data = ORATE_DATA_DIR;
  fs::path annotations = fs::path(ORATE_SOURCE_DIR) / "tests/data/motion-db/bandai.annotations.json";
  int seeds = 3;
  int first_seed = 0;  // seeds first_seed .. first_seed + seeds - 1
  bool tags = false;  // print each tag's hit or miss (the first seed)
  std::string text;       // --builtin: this text alone
  fs::path audio;         // --builtin: this speech alone (no text), as orate animate --audio
  fs::path plan_out;      // the last seed's plan JSON, as orate animate writes it (--builtin --text, --audio)
  fs::path paragraph = fs::path(ORATE_SOURCE_DIR) / "bench/eval_body_paragraph.txt";
  body::RetrievalOptions retrieval;
  body::SynthesisOptions synthesis;
  body::SegmentationOptions segmentation;
};

struct Row {
  std::string name;
  std::vector<pipeline::BodyEvalReport> reports;
};

// A random walk through the graph: random first node, then random out-edges, each node at its
// own speed, the last one trimmed at the speech's end.
body::RetrievalPlan random_walk(const body::MotionDatabase& db, double duration, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  body::RetrievalPlan plan;
  plan.duration_seconds = duration;
  int node = std::uniform_int_distribution<int>(0, static_cast<int>(db.nodes.size()) - 1)(random);
  double t = 0.0;
  while (t < duration - 1e-9) {
    body::PlannedNode p;
    p.node = node;
    p.start_seconds = t;
    const double seconds = db.node_seconds(node);
    p.end_seconds = std::min(duration, t + seconds);
    p.node_frames = std::max(1, static_cast<int>(std::lround((p.end_seconds - t) * db.frame_rate)));
    p.node_frames = std::min(p.node_frames, db.nodes[static_cast<std::size_t>(node)].frame_count());
    plan.nodes.push_back(p);
    t = p.end_seconds;
    const auto edges = db.out_edges(node);
    node = edges[std::uniform_int_distribution<std::size_t>(0, edges.size() - 1)(random)].to;
  }
  return plan;
}

audio::AudioBuffer cut(const audio::AudioBuffer& audio, double start, double end) {
  audio::AudioBuffer out;
  out.sample_rate = audio.sample_rate;
  const auto a = static_cast<std::size_t>(start * audio.sample_rate);
  const auto b = std::min(audio.samples.size(), static_cast<std::size_t>(end * audio.sample_rate));
  out.samples.assign(audio.samples.begin() + static_cast<std::ptrdiff_t>(a),
                     audio.samples.begin() + static_cast<std::ptrdiff_t>(b));
  return out;
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

std::string number(double x) { return fmt::format("{:.2f}", x); }

// Mean over the row's reports, with the range when they differ.
template <typename F>
std::string cell(const Row& row, F&& get) {
  std::vector<double> values;
  for (const auto& r : row.reports) {
    const auto v = get(r);
    if (v) values.push_back(*v);
  }
  if (values.empty()) return "-";
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  if (values.size() == 1 || *hi - *lo < 0.005) return number(mean(values));
  return number(mean(values)) + " (" + number(*lo) + "-" + number(*hi) + ")";
}

void print_rows(const std::vector<Row>& rows) {
  std::printf("| motion | strokes on onsets (z) | holds on onsets (z) | envelope r (best lag s) | "
              "roughness | skating cm/s | diversity cm |\n|---|---|---|---|---|---|---|\n");
  for (const auto& row : rows) {
    using R = pipeline::BodyEvalReport;
    using O = std::optional<double>;
    std::printf("| %s | %s (%s) | %s (%s) | %s (%s) | %s | %s | %s |\n", row.name.c_str(),
                cell(row, [](const R& r) -> O { return r.rhythm.maxima.score; }).c_str(),
                cell(row, [](const R& r) -> O { return r.rhythm.maxima.z_score; }).c_str(),
                cell(row, [](const R& r) -> O { return r.rhythm.minima.score; }).c_str(),
                cell(row, [](const R& r) -> O { return r.rhythm.minima.z_score; }).c_str(),
                cell(row, [](const R& r) -> O { return r.rhythm.envelope_correlation; }).c_str(),
                cell(row, [](const R& r) -> O { return r.rhythm.best_lag_seconds; }).c_str(),
                cell(row, [](const R& r) -> O {
                  return r.roughness ? O(r.roughness->roughness) : std::nullopt;
                }).c_str(),
                cell(row, [](const R& r) -> O { return r.skating.mean_speed_cm_per_s; }).c_str(),
                cell(row, [](const R& r) -> O {
                  return r.diversity ? O(r.diversity->mean_distance_cm) : std::nullopt;
                }).c_str());
  }
}

// Evaluation of a synthesised plan's clip against `speech`, with its joins (no text: no tags).
pipeline::BodyEvalReport evaluate(const body::MotionDatabase& db, const motion::Clip& clip,
                                  const body::RetrievalPlan& plan,
                                  const body::SpeechRhythm& speech,
                                  const motion::Clip* other = nullptr) {
  pipeline::BodyEvalInput input;
  input.motion = clip;
  input.speech = speech;
  input.plan = pipeline::BodyPlanSummary{body::join_times(db, plan), {}, 0, 0, {}, {}};
  if (other) input.other = *other;
  return pipeline::evaluate_body(input);
}

// The facade orate animate calls (pipeline::animate_body) for one seed with the bench's
// retrieval and synthesis settings; with --plan-out, the last seed's plan JSON is written as
// orate animate writes it.
pipeline::BodyPerformance perform(const Settings& settings, const pipeline::Analysis& analysis,
                                  const body::MotionDatabase& db, int seed) {
  pipeline::BodyOptions options;
  options.retrieval = settings.retrieval;
  options.synthesis = settings.synthesis;
  options.retrieval.seed = static_cast<std::uint64_t>(seed);
  pipeline::BodyPerformance performance = pipeline::animate_body(analysis, db, options);
  if (!settings.plan_out.empty() && seed == settings.first_seed + settings.seeds - 1)
    write_text_file(settings.plan_out, pipeline::plan_json(performance, analysis).dump(2) + "\n");
  return performance;
}

void rhythm_half_against_half(const Settings& settings) {
  const fs::path zeggs = settings.data / "mocap/zeggs/067_Speech_2_x_1_0.bvh";
  const motion::Clip take = motion::read_bvh(zeggs);
  const audio::AudioBuffer speech = audio::load_audio(zeggs.parent_path() / "067_Speech_2_x_1_0.wav");
  const int half = take.frame_count() / 2;
  std::vector<Row> rows = {{"real mocap (human reference)", {}}, {"orate, retrieved", {}},
                           {"orate against reversed audio", {}}, {"random walk", {}}};
  for (int test = 0; test < 2; ++test) {
    // The database: the other half plus the Bandai gestures.
    const fs::path dir = fs::temp_directory_path() / fmt::format("orate-eval-body-{}", test);
    fs::remove_all(dir);
    fs::create_directories(dir / "zeggs");
    const int first = test == 0 ? half : 0, end = test == 0 ? take.frame_count() : half;
    motion::write_bvh(dir / "zeggs/zeggs_half.bvh", motion::slice(take, first, end));
    fs::create_directory_symlink(settings.data / "mocap/bandai", dir / "bandai");
    body::BuildOptions build;
    build.annotations = settings.annotations;
    build.skeleton_source = "zeggs_half";
    build.segmentation = settings.segmentation;
    const body::MotionDatabase db = body::build_motion_database(dir, build);
    fs::remove_all(dir);

    const int test_first = test == 0 ? 0 : half, test_end = test == 0 ? half : take.frame_count();
    const double t0 = test_first / take.frame_rate, t1 = test_end / take.frame_rate;
    const auto audio = cut(speech, t0, t1);
    const double duration = audio.duration();
    // The speech alone through the facade orate animate --audio calls: recognition, its cues,
    // the first word's lead, the envelope and onsets, retrieval and synthesis with their defaults.
    pipeline::AnalyzeRequest request;
    request.audio = audio;
    const pipeline::Analysis analysis = pipeline::analyze(request);
    const auto& features = analysis.features;
    const auto rhythm = pipeline::speech_rhythm(features, duration);
    auto reversed_audio = audio;
    std::reverse(reversed_audio.samples.begin(), reversed_audio.samples.end());
    const auto reversed = pipeline::speech_rhythm(audio::extract_features(reversed_audio), duration);

    pipeline::BodyEvalInput human;
    human.motion = motion::slice(take, test_first, test_end);
    human.speech = rhythm;
    rows[0].reports.push_back(pipeline::evaluate_body(human));

    std::vector<motion::Clip> clips;
    std::vector<body::RetrievalPlan> plans;
    for (int seed = settings.first_seed; seed < settings.first_seed + settings.seeds; ++seed) {
      pipeline::BodyPerformance performance = perform(settings, analysis, db, seed);
      plans.push_back(std::move(performance.plan));
      clips.push_back(std::move(performance.clip));
    }
    for (int seed = 0; seed < settings.seeds; ++seed) {
      const auto s = static_cast<std::size_t>(seed);
      const motion::Clip* other = settings.seeds > 1 ? &clips[(s + 1) % clips.size()] : nullptr;
      rows[1].reports.push_back(evaluate(db, clips[s], plans[s], rhythm, other));
      rows[2].reports.push_back(evaluate(db, clips[s], plans[s], reversed));
      const auto walk = random_walk(db, duration, 1000 + s);
      rows[3].reports.push_back(
          evaluate(db, body::synthesize_motion(db, walk, settings.synthesis), walk, rhythm));
    }
    std::fprintf(stderr, "half %d: database of %zu nodes, %.1f s of test speech\n", test,
                 db.nodes.size(), duration);
  }
  std::printf("\nRhythm, ZEGGS take half against half (both ways, %d seeds each; mean (range)):\n\n",
              settings.seeds);
  print_rows(rows);
}

// Sentences whose semantic words the ZEGGS + Bandai database can perform (greeting, farewell,
// thanks, here, you, yes, left, right, up). "Spaced": one such word per sentence, so that a
// whole-take Bandai gesture (1.7-7.5 s) fits around each; "crowded": several within a second or
// two, which no database of gestures that long can all perform.
const std::vector<std::string> kSpacedSentences = {
    "Hello everyone. We have a long afternoon ahead of us, so let us begin.",
    "Thank you so much for coming tonight. It means a great deal to all of us.",
    "Please look over here for a moment. This chart shows how far we have come this year.",
    "Yes, that is exactly what I meant. We should have started this a long time ago.",
    "The exit is on the left, just past the stairs and the big windows.",
    "Now put both hands up, and keep them there until the music stops.",
    "Goodbye, my friends. It was a wonderful evening and a pleasure to host it.",
    "I want to hear from you. The new schedule starts on the first of the month.",
    "Thanks again for all the help with the move last weekend.",
    "The station is to the right of the old church, next to the market square.",
};
const std::vector<std::string> kCrowdedSentences = {
    "Hello everyone, and welcome.",
    "If you agree with the plan, raise your hands up.",
    "Goodbye, my friends. I hope to see you again very soon.",
    "The exit is on your left, and the stairs are on your right.",
    "Yes, thank you, that is right here.",
};

// With --tags: each tag of seed 0's performance, covered or missed, with the slot playing at its
// stroke (where the cause of a miss shows: a beat, a gesture of another kind, a stroke too far).
void print_tags(const pipeline::Analysis& analysis, const pipeline::BodyPerformance& performance,
                const std::vector<std::size_t>& cues, const body::SemanticCoverage& result) {
  const auto& nodes = performance.plan.nodes;
  for (std::size_t k = 0; k < cues.size(); ++k) {
    const auto& cue = performance.cues[cues[k]];
    std::string slot = "no slot";
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const auto& p = nodes[i];
      const auto& source = performance.sources[i];
      if (cue.stroke_time >= p.start_seconds && (cue.stroke_time < p.end_seconds || i + 1 == nodes.size()))
        slot = fmt::format("slot {:.2f}-{:.2f} s: {}, stroke {:.2f} s ({})", p.start_seconds,
                           p.end_seconds, source.kind ? text::to_string(*source.kind) : "beat",
                           source.stroke, source.take);
    }
    std::fprintf(stderr, "  %s %-10s %-9s %6.2f s  %s\n", result.tag_covered[k] ? "hit " : "MISS",
                 analysis.semantic.at(performance.cue_tags[cues[k]]).word.c_str(),
                 std::string(text::to_string(cue.kind)).c_str(), cue.stroke_time, slot.c_str());
  }
}

void semantic_coverage(const Settings& settings, const body::MotionDatabase& db,
                       const std::vector<std::string>& sentences, const char* name,
                       const char* database) {
  std::vector<bool> present(text::kSemanticKindCount, false);
  for (const auto& node : db.nodes)
    if (node.kind) present[static_cast<std::size_t>(*node.kind)] = true;
  int tags = 0, covered = 0, other_tags = 0;
  std::printf("\nSemantic coverage, %s, %s database, %d seeds:\n\n"
              "| text | tags with a gesture kind | covered (per seed) |\n|---|---|---|\n",
              name, database, settings.seeds);
  for (const auto& sentence : sentences) {
    pipeline::AnalyzeRequest request;
    request.text = sentence;
    const auto analysis = pipeline::analyze(request);
    if (settings.tags) std::fprintf(stderr, "%s\n", sentence.c_str());
    std::string kinds, per_seed;
    for (int seed = settings.first_seed; seed < settings.first_seed + settings.seeds; ++seed) {
      const bool first = seed == settings.first_seed;
      const auto performance = perform(settings, analysis, db, seed);
      std::vector<body::SemanticCue> wanted;
      std::vector<std::size_t> wanted_cues;  // their indices in performance.cues
      for (std::size_t c = 0; c < performance.cues.size(); ++c) {
        const auto& cue = performance.cues[c];
        if (cue.kind != text::SemanticKind::clip && present[static_cast<std::size_t>(cue.kind)]) {
          wanted.push_back(cue);
          wanted_cues.push_back(c);
        } else if (first) {
          ++other_tags;
        }
      }
      const auto result = body::semantic_coverage(wanted, body::performed_gestures(db, performance.plan));
      if (settings.tags && first) print_tags(analysis, performance, wanted_cues, result);
      tags += result.tags;
      covered += result.covered;
      per_seed += fmt::format("{}{}/{}", per_seed.empty() ? "" : " ", result.covered, result.tags);
      if (first)
        for (const auto& cue : wanted) kinds += fmt::format("{}{}", kinds.empty() ? "" : " ", text::to_string(cue.kind));
    }
    std::printf("| %s | %s | %s |\n", sentence.c_str(), kinds.c_str(), per_seed.c_str());
  }
  std::printf("\nCoverage: %d of %d tags (%.3f); %d tags of kinds the database lacks were left to "
              "beat gestures.\n", covered, tags, tags ? static_cast<double>(covered) / tags : 1.0,
              other_tags);
}

// One speech alone through the facade orate animate --audio calls: a line per seed with its
// nodes and plan cost; --plan-out writes the last seed's plan JSON.
void speech_alone(const Settings& settings, const body::MotionDatabase& db) {
  pipeline::AnalyzeRequest request;
  request.audio = audio::load_audio(settings.audio);
  const pipeline::Analysis analysis = pipeline::analyze(request);
  for (int seed = settings.first_seed; seed < settings.first_seed + settings.seeds; ++seed) {
    const auto performance = perform(settings, analysis, db, seed);
    std::printf("%s, seed %d: %zu nodes, cost %.3f\n", settings.audio.string().c_str(), seed,
                performance.plan.nodes.size(), performance.plan.total_cost);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Settings settings;
  bool builtin = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--data" && has_value) settings.data = argv[++i];
    else if (arg == "--seeds" && has_value) settings.seeds = std::max(1, std::atoi(argv[++i]));
    else if (arg == "--first-seed" && has_value) settings.first_seed = std::max(0, std::atoi(argv[++i]));
    else if (arg == "--text" && has_value) settings.text = argv[++i];
    else if (arg == "--audio" && has_value) settings.audio = argv[++i];
    else if (arg == "--plan-out" && has_value) settings.plan_out = argv[++i];
    else if (arg == "--lambda-r" && has_value) settings.retrieval.lambda_r = std::atof(argv[++i]);
    else if (arg == "--lambda-s" && has_value) settings.retrieval.lambda_s = std::atof(argv[++i]);
    else if (arg == "--lambda-t" && has_value) settings.retrieval.lambda_t = std::atof(argv[++i]);
    else if (arg == "--beat-weight" && has_value) settings.retrieval.beat_weight = std::atof(argv[++i]);
    else if (arg == "--level-weight" && has_value) settings.retrieval.level_weight = std::atof(argv[++i]);
    else if (arg == "--contact-speed" && has_value) settings.synthesis.contact_speed = std::atof(argv[++i]);
    else if (arg == "--contact-height" && has_value) settings.synthesis.contact_height = std::atof(argv[++i]);
    else if (arg == "--min-node" && has_value) settings.segmentation.min_node_seconds = std::atof(argv[++i]);
    else if (arg == "--max-node" && has_value) settings.segmentation.max_node_seconds = std::atof(argv[++i]);
    else if (arg == "--stroke-shift" && has_value) settings.retrieval.max_stroke_shift_seconds = std::atof(argv[++i]);
    else if (arg == "--blend" && has_value) settings.synthesis.blend_seconds = std::atof(argv[++i]);
    else if (arg == "--calm-seconds" && has_value) settings.synthesis.pause_calm_seconds = std::atof(argv[++i]);
    else if (arg == "--pause-ramp" && has_value) settings.synthesis.pause_ramp_seconds = std::atof(argv[++i]);
    else if (arg == "--min-pause" && has_value) settings.retrieval.min_pause_seconds = std::atof(argv[++i]);
    else if (arg == "--temperature" && has_value) settings.retrieval.temperature = std::atof(argv[++i]);
    else if (arg == "--builtin") builtin = true;
    else if (arg == "--tags") settings.tags = true;
    else if (arg == "--paragraph" && has_value) settings.paragraph = argv[++i];
    else {
      std::fprintf(stderr, "usage: eval_body [--data DIR] [--seeds N] [--lambda-r X] [--lambda-s X] "
                           "[--lambda-t X] [--beat-weight X] [--level-weight X] "
                           "[--stroke-shift S] [--blend S] [--calm-seconds S] "
                           "[--pause-ramp S] [--min-pause S] [--contact-speed X] "
                           "[--contact-height X] [--min-node S] [--max-node S] "
                           "[--temperature X] [--first-seed K] "
                           "[--builtin [--paragraph FILE | --text T [--plan-out F] | --audio WAV [--plan-out F]]] [--tags]\n");
      return 2;
    }
  }
  log::set_level(log::Level::error);
  try {
    if (builtin) {
      // The built-in gesture library's database: semantic coverage only (its rhythm on the ZEGGS
      // speech is measured with orate animate + eval body, docs/benchmarks.md).
      const auto& db = pipeline::default_motion_database();
      if (!settings.text.empty()) {
        semantic_coverage(settings, db, {settings.text}, "the text given", "built-in gestures");
        return 0;
      }
      if (!settings.audio.empty()) {
        speech_alone(settings, db);
        return 0;
      }
      semantic_coverage(settings, db, kSpacedSentences, "spaced sentences", "built-in gestures");
      semantic_coverage(settings, db, kCrowdedSentences, "crowded sentences", "built-in gestures");
      // Issue 8's acceptance: a paragraph dense with semantic words of many kinds, read as one.
      semantic_coverage(settings, db,
                        {std::string(trim_ascii(read_text_file(settings.paragraph, kMaxParagraphBytes)))},
                        "the acceptance paragraph", "built-in gestures");
      return 0;
    }
    rhythm_half_against_half(settings);
    body::BuildOptions build;
    build.annotations = settings.annotations;
    build.skeleton_source = "zeggs/067_Speech_2_x_1_0.bvh";
    const auto db = body::build_motion_database(settings.data / "mocap", build);
    semantic_coverage(settings, db, kSpacedSentences, "spaced sentences", "ZEGGS + Bandai");
    semantic_coverage(settings, db, kCrowdedSentences, "crowded sentences", "ZEGGS + Bandai");
  } catch (const Error& e) {
    std::fprintf(stderr, "eval_body: %s\n", e.what());
    return 1;
  }
  return 0;
}
