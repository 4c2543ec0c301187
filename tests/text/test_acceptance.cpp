// The acceptance figures of issue 3 on the labelled sets in data/ (written for orate; the
// conventions are in docs/text.md). bench/eval_text prints the same figures with the tables.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "orate/core/error.hpp"

#include "orate/text/analysis.hpp"
#include "orate/text/evaluate.hpp"
#include "orate/text/lexicon.hpp"

namespace orate::text {
namespace {

const std::filesystem::path kData = std::filesystem::path(ORATE_SOURCE_DIR) / "tests/text/data";

// Required by the issue.
constexpr double kMinPrecision = 0.9;
constexpr double kMinRecall = 0.9;
constexpr double kMinIntentionAccuracy = 0.8;
constexpr double kMinNeutralUntagged = 0.9;
constexpr double kMaxMillisecondsFor10kWords = 100.0;

void check_set(const char* file, std::size_t min_sentences) {
  auto set = load_labelled(kData / file);
  ASSERT_GE(set.size(), min_sentences);
  auto report = evaluate(set);
  std::string mistakes;
  for (const auto& m : report.mistakes) mistakes += m + "\n";
  EXPECT_GE(report.precision(), kMinPrecision) << mistakes;
  EXPECT_GE(report.recall(), kMinRecall) << mistakes;
  EXPECT_GE(report.intention_accuracy(), kMinIntentionAccuracy) << mistakes;
  EXPECT_GE(report.neutral_untagged(), kMinNeutralUntagged) << mistakes;
  std::size_t neutral = 0;
  for (const auto& item : set) neutral += !item.intention;
  EXPECT_GE(neutral, set.size() / 4);  // enough neutral sentences for the figure to mean something
}

TEST(Acceptance, English) { check_set("labelled_en.tsv", 150); }
TEST(Acceptance, Mandarin) { check_set("labelled_zh.tsv", 80); }

TEST(Acceptance, LabelledSetsAreWellFormed) {
  auto dir = std::filesystem::path(ORATE_BINARY_DIR) / "test-output";
  std::filesystem::create_directories(dir);
  auto bad = dir / "bad_labels.tsv";
  {
    std::ofstream out(bad);
    out << "Hello.\tgreeting\tneutral\nTurn left.\tsideways\tneutral\n";
  }
  EXPECT_THROW(load_labelled(bad), Error);
}

TEST(Acceptance, TenThousandWordsInUnder100Ms) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "timing is meaningless under the sanitizers";
#else
  for (const char* file : {"labelled_en.tsv", "labelled_zh.tsv"}) {
    auto set = load_labelled(kData / file);
    std::string text;
    while (analyze_text(text).words.size() < 10000)
      for (const auto& item : set) text += item.text + " ";
    double best = 1e9;
    for (int run = 0; run < 3; ++run) {
      auto start = std::chrono::steady_clock::now();
      auto analysis = analyze_text(text);
      best = std::min(best, std::chrono::duration<double, std::milli>(
                                std::chrono::steady_clock::now() - start).count());
      EXPECT_GE(analysis.words.size(), 10000u);
    }
    EXPECT_LT(best, kMaxMillisecondsFor10kWords) << file;
  }
#endif
}

}  // namespace
}  // namespace orate::text
