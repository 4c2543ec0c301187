// Scoring the text analysis on a labelled set (tests/text/data/*.tsv): semantic-tag precision and
// recall per kind, intention accuracy and its confusion table. bench/eval_text prints it; the
// acceptance test checks the thresholds.
//
//   auto set = orate::text::load_labelled("tests/text/data/labelled_en.tsv");
//   auto report = orate::text::evaluate(set);
//   std::cout << orate::text::format_report(report, "English");
//
// File format: one sentence per line, `text<TAB>kinds<TAB>intention`, kinds separated by spaces
// (a kind once per word that carries it; `-` for none), intention one of the 7 tags or
// `neutral`. Lines starting with # and blank lines are skipped.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "orate/text/tags.hpp"

namespace orate::text {

struct LabelledSentence {
  std::string text;
  std::vector<SemanticKind> kinds;
  std::optional<IntentionTag> intention;  // nullopt: neutral
  std::size_t line = 0;
};

// Throws orate::Error naming the file and line for an unknown kind or tag or a missing field.
std::vector<LabelledSentence> load_labelled(const std::filesystem::path& path);

struct EvaluationReport {
  struct Counts {
    std::size_t true_positives = 0, false_positives = 0, false_negatives = 0;
  };
  std::array<Counts, kSemanticKindCount> per_kind{};
  Counts semantic;
  // confusion[expected][predicted]; index 7 is neutral.
  std::array<std::array<std::size_t, kIntentionTagCount + 1>, kIntentionTagCount + 1> confusion{};
  std::size_t sentences = 0;
  std::vector<std::string> mistakes;  // one line per wrong sentence, for reading

  double precision() const;
  double recall() const;
  double intention_accuracy() const;
  double neutral_untagged() const;  // share of neutral-labelled sentences with no intention
};

// The predicted intention of an utterance: its strongest sentence intention.
EvaluationReport evaluate(const std::vector<LabelledSentence>& set);

// Markdown: the summary figures, the per-kind table and the confusion table.
std::string format_report(const EvaluationReport& report, std::string_view title);

}  // namespace orate::text
