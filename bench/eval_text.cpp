// Accuracy and speed of the text analysis on the labelled sets in tests/text/data; prints
// Markdown tables for docs/benchmarks.md.
//   build/bench/eval_text                      # figures, per-kind table, confusion table, speed
//   build/bench/eval_text --mistakes           # also every sentence it gets wrong
//   build/bench/eval_text --text "Turn left."  # the analysis of one text
#include <fmt/format.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "orate/core/error.hpp"
#include "orate/text/analysis.hpp"
#include "orate/text/evaluate.hpp"
#include "orate/text/lexicon.hpp"

using namespace orate;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

void dump(const std::string& input) {
  auto analysis = text::analyze_text(text::parse_markup(input, "--text"));
  fmt::print("language {}; {} words:", analysis.language, analysis.words.size());
  for (const auto& w : analysis.words) fmt::print(" [{}]", w.text);
  fmt::print("\n");
  for (const auto& s : analysis.sentences)
    fmt::print("sentence \"{}\" {} {:.2f}\n", s.text, s.intention ? to_string(*s.intention) : "neutral", s.intensity);
  for (const auto& p : analysis.phrases)
    fmt::print("  phrase \"{}\" {} {:.2f}\n", p.text, p.intention ? to_string(*p.intention) : "neutral", p.intensity);
  for (const auto& t : analysis.semantic)
    fmt::print("semantic {} \"{}\" word \"{}\" [{}, {}){}\n", to_string(t.kind), t.text,
               analysis.words[t.word].text, t.begin, t.end, t.forced ? " forced" : "");
  for (const auto& i : analysis.intentions)
    fmt::print("intention {} {:.2f} [{}, {}){}\n", to_string(i.tag), i.intensity, i.begin, i.end,
               i.forced ? " forced" : "");
  for (const auto& p : analysis.pauses) fmt::print("pause {:.3f} s at {}\n", p.seconds, p.at);
}

// Analyses a text of at least `words` words built from the set's sentences; best of 5 runs.
void speed(const std::vector<text::LabelledSentence>& set, std::size_t words, std::string_view name) {
  std::string big;
  while (text::analyze_text(big).words.size() < words) {
    for (const auto& item : set) {
      big += item.text;
      big += ' ';
    }
  }
  double best = 1e9;
  std::size_t n = 0;
  for (int run = 0; run < 5; ++run) {
    auto start = Clock::now();
    auto analysis = text::analyze_text(big);
    best = std::min(best, ms_since(start));
    n = analysis.words.size();
  }
  fmt::print("| {} | {} | {} | {:.1f} | {:.0f} |\n", name, n, big.size(), best,
             static_cast<double>(n) / best * 1000.0);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::filesystem::path data = std::filesystem::path(ORATE_SOURCE_DIR) / "tests/text/data";
    bool mistakes = false;
    for (int i = 1; i < argc; ++i) {
      if (!std::strcmp(argv[i], "--text") && i + 1 < argc) {
        dump(argv[++i]);
        return 0;
      }
      if (!std::strcmp(argv[i], "--data") && i + 1 < argc) data = argv[++i];
      else if (!std::strcmp(argv[i], "--mistakes")) mistakes = true;
      else {
        std::cerr << "usage: eval_text [--data DIR] [--mistakes] | --text TEXT\n";
        return 2;
      }
    }
    auto start = Clock::now();
    text::vader_lexicon();
    double vader_ms = ms_since(start);
    start = Clock::now();
    text::mandarin_dictionary();
    double jieba_ms = ms_since(start);
    fmt::print("Lexicons: VADER {} entries loaded in {:.0f} ms; jieba {} words loaded in {:.0f} ms\n\n",
               text::vader_lexicon().size(), vader_ms, text::mandarin_dictionary().size(), jieba_ms);
    auto en = text::load_labelled(data / "labelled_en.tsv");
    auto zh = text::load_labelled(data / "labelled_zh.tsv");
    auto all = en;
    all.insert(all.end(), zh.begin(), zh.end());
    for (auto [set, title] : {std::pair{&en, "English"}, std::pair{&zh, "Mandarin"}, std::pair{&all, "Both"}}) {
      auto report = text::evaluate(*set);
      fmt::print("{}\n", text::format_report(report, title));
      if (mistakes && set != &all)
        for (const auto& m : report.mistakes) fmt::print("- {}\n", m);
      fmt::print("\n");
    }
    // Held out: written after tuning, never tuned on.
    for (auto [file, title] : {std::pair{"heldout_en.tsv", "English, held out"},
                               std::pair{"heldout_zh.tsv", "Mandarin, held out"}}) {
      if (!std::filesystem::exists(data / file)) continue;
      auto report = text::evaluate(text::load_labelled(data / file));
      fmt::print("{}\n", text::format_report(report, title));
      if (mistakes)
        for (const auto& m : report.mistakes) fmt::print("- {}\n", m);
      fmt::print("\n");
    }
    fmt::print("Speed (lexicons loaded; best of 5)\n\n| text | words | bytes | ms | words/s |\n|---|---|---|---|---|\n");
    speed(en, 10000, "English");
    speed(zh, 10000, "Mandarin");
  } catch (const Error& e) {
    std::cerr << "eval_text: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
