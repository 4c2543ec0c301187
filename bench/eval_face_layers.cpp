// The face beyond the lips (issue 6), for docs/benchmarks.md: intention expressions on the
// text-analysis sets, blink statistics over a minute of speech, weight ranges and per-frame
// changes, bilabial closure before and after fusion, seed diversity, and speed.
//
//   eval_face_layers [--seeds N]   (N seeds for the blink statistics, default 30)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "bilabial_sentences.hpp"
#include "orate/core/log.hpp"
#include "orate/face/lip_metrics.hpp"
#include "orate/pipeline/animate.hpp"
#include "orate/text/evaluate.hpp"

using namespace orate;
using face::BlendShape;

namespace {

const std::filesystem::path kTextData = std::filesystem::path(ORATE_SOURCE_DIR) / "tests/text/data";


pipeline::Performance perform(const std::string& text, std::uint64_t seed = 0) {
  pipeline::AnimateRequest request;
  request.analyze.text = text;
  request.face.seed = seed;
  request.lip_model = pipeline::LipModelChoice::coarticulation;
  return pipeline::animate(request);
}

struct Coverage {
  int intentions = 0, shown = 0;
  double share_sum = 0.0;  // seen / (intensity x weight) at the apex
};

void intention_coverage(const char* file, std::map<std::string, Coverage>& per_tag, int& neutral,
                        int& neutral_with_expression) {
  const auto& library = face::default_expression_library();
  for (const auto& item : text::load_labelled(kTextData / file)) {
    const auto p = perform(item.text, item.line);
    bool tagged = false;
    for (const auto& i : p.analysis.intentions) {
      if (!i.timed) continue;
      tagged = true;
      auto& c = per_tag[std::string(text::to_string(i.intention.tag))];
      ++c.intentions;
      double best = 0.0;
      for (const auto& e : p.expressions) {
        if (e.conversational || e.group != text::to_string(i.intention.tag) ||
            e.apex < i.start - 1e-6 || e.apex > i.end + 1e-6)
          continue;
        for (const auto& [shape, weight] : library.expressions[e.expression].channels)
          if (!face::lip_owned(shape))
            best = std::max(best, p.face.sample(shape, e.apex) / (i.intention.intensity * weight));
      }
      c.shown += best >= 0.5;
      c.share_sum += std::min(best, 1.0);
    }
    if (!tagged) {
      ++neutral;
      neutral_with_expression += std::any_of(p.expressions.begin(), p.expressions.end(),
                                             [](const auto& e) { return !e.conversational; });
    }
  }
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  log::set_level(log::Level::warn);
  int seeds = 30;
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) seeds = std::atoi(argv[++i]);

  // 1. Intentions.
  std::map<std::string, Coverage> per_tag;
  int neutral = 0, neutral_with_expression = 0;
  intention_coverage("labelled_en.tsv", per_tag, neutral, neutral_with_expression);
  intention_coverage("labelled_zh.tsv", per_tag, neutral, neutral_with_expression);
  std::printf("## Intention expressions (labelled_en + labelled_zh, synthesised)\n\n");
  std::printf(
      "| tag | timed intentions | shown at apex >= 0.5 x | mean apex share |\n|---|---|---|---|\n");
  for (const auto& [tag, c] : per_tag)
    std::printf("| %s | %d | %d | %.2f |\n", tag.c_str(), c.intentions, c.shown,
                c.share_sum / std::max(1, c.intentions));
  std::printf("\nneutral sentences: %d, with an intention expression: %d\n\n", neutral,
              neutral_with_expression);

  // 2. Blinks over a minute of speech.
  std::string minute;
  {
    const auto set = text::load_labelled(kTextData / "labelled_en.tsv");
    for (std::size_t i = 0; i < 40 && i < set.size(); ++i) minute += set[i].text + " ";
  }
  const auto base = perform(minute);
  std::vector<double> rates;
  double shortest = 1e9, longest = 0.0;
  std::map<std::string, int> causes;
  int total = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    pipeline::FaceOptions options;
    options.seed = static_cast<std::uint64_t>(seed);
    const auto face = pipeline::animate_face(base.analysis, base.lips, nullptr, options);
    rates.push_back(60.0 * static_cast<double>(face.blinks.size()) / base.lips.duration());
    for (const auto& b : face.blinks) {
      shortest = std::min(shortest, b.duration);
      longest = std::max(longest, b.duration);
      constexpr const char* kCauses[] = {"spontaneous", "phrase boundary", "gaze shift", "double"};
      ++causes[kCauses[static_cast<int>(b.cause)]];
      ++total;
    }
  }
  double mean = 0.0, sd = 0.0;
  for (double r : rates) mean += r / static_cast<double>(rates.size());
  for (double r : rates) sd += (r - mean) * (r - mean) / static_cast<double>(rates.size());
  std::printf("## Blinks (%.1f s of speech, %d seeds)\n\n", base.lips.duration(), seeds);
  std::printf("per minute: mean %.1f, sd %.1f, min %.1f, max %.1f; durations %.0f-%.0f ms\n", mean,
              std::sqrt(sd), *std::min_element(rates.begin(), rates.end()),
              *std::max_element(rates.begin(), rates.end()), 1000 * shortest, 1000 * longest);
  std::printf("causes:");
  for (const auto& [cause, n] : causes) std::printf(" %s %.0f%%", cause.c_str(), 100.0 * n / total);
  std::printf("\n\n");

  // 3. Closure, ranges and per-frame changes, with every intention forced at full intensity.
  int bilabials = 0, closed_lips = 0, closed_fused = 0, out_of_range = 0;
  std::map<std::string, double> lips_step, fused_step;
  auto group_of = [](BlendShape s) -> std::string {
    const auto n = face::name(s);
    if (n.starts_with("eyeBlink")) return "eyeBlink (opening)";
    if (n.starts_with("eyeLook")) return "eyeLook (gaze)";
    if (face::lip_owned(s)) return "lip-owned (jaw, close, funnel, ...)";
    if (face::is_lip_sync_channel(s)) return "other mouth (smile, frown, ...)";
    return "upper face (brows, squint, wide, cheeks, nose)";
  };
  for (std::size_t t = 0; t < text::kIntentionTagCount; ++t) {
    const auto tag = text::to_string(static_cast<text::IntentionTag>(t));
    for (const char* sentence : bench::kBilabialSentences) {
      const auto p = perform("[emotion:" + std::string(tag) + " 1]" + sentence);
      const auto before = face::bilabial_closure(p.lips, p.analysis.speech);
      const auto after = face::bilabial_closure(p.face, p.analysis.speech);
      bilabials += before.total;
      closed_lips += before.closed;
      closed_fused += after.closed;
      for (float w : p.face.weights) out_of_range += !(w >= 0.0f && w <= 1.0f);
      for (auto s : face::all_blend_shapes()) {
        const bool blink = face::name(s).starts_with("eyeBlink");
        auto& a = lips_step[group_of(s)];
        auto& b = fused_step[group_of(s)];
        for (int f = 1; f < p.face.frame_count; ++f) {
          a = std::max(a, static_cast<double>(std::abs(p.lips.at(f, s) - p.lips.at(f - 1, s))));
          double change = p.face.at(f, s) - p.face.at(f - 1, s);
          b = std::max(b, blink ? -change : std::abs(change));
        }
      }
    }
  }
  std::printf("## Fusion (12 bilabial sentences x 7 intentions forced at 1.0, 30 fps)\n\n");
  std::printf(
      "bilabial closure: lips %d/%d (%.1f%%), fused %d/%d (%.1f%%); weights outside "
      "[0, 1]: %d\n\n",
      closed_lips, bilabials, 100.0 * closed_lips / bilabials, closed_fused, bilabials,
      100.0 * closed_fused / bilabials, out_of_range);
  std::printf("| channels | max per-frame change, lips alone | fused |\n|---|---|---|\n");
  for (const auto& [group, step] : fused_step)
    std::printf("| %s | %.3f | %.3f |\n", group.c_str(), lips_step[group], step);

  // 4. Seeds, and speed on the minute of speech.
  auto upper_difference = [&](const face::FaceTrack& a, const face::FaceTrack& b) {
    double sum = 0.0;
    for (int f = 0; f < a.frame_count; ++f)
      for (auto s : face::upper_face_channels()) sum += std::abs(a.at(f, s) - b.at(f, s));
    return sum / (a.frame_count * static_cast<double>(face::upper_face_channels().size()));
  };
  pipeline::FaceOptions one, two;
  one.seed = 1;
  two.seed = 2;
  const auto a = pipeline::animate_face(base.analysis, base.lips, nullptr, one).face;
  const auto a2 = pipeline::animate_face(base.analysis, base.lips, nullptr, one).face;
  const auto b = pipeline::animate_face(base.analysis, base.lips, nullptr, two).face;
  std::printf(
      "\n## Seeds\n\nmean |difference| per upper-face channel and frame: seed 1 vs 1: "
      "%.4f, seed 1 vs 2: %.4f\n",
      upper_difference(a, a2), upper_difference(a, b));
  std::vector<double> times;
  for (int run = 0; run < 7; ++run) {
    const auto start = std::chrono::steady_clock::now();
    auto face = pipeline::animate_face(base.analysis, base.lips, nullptr, one);
    times.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::printf(
      "\n## Speed\n\nupper face + eyes + expressions + fusion: %.1f ms per minute of "
      "speech (median of 7)\n",
      1000.0 * median(times) * 60.0 / base.lips.duration());
  return 0;
}
