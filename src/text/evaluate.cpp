#include "orate/text/evaluate.hpp"

#include <fmt/format.h>

#include <fstream>
#include <map>
#include <sstream>

#include "orate/core/error.hpp"
#include "orate/text/analysis.hpp"

namespace orate::text {

namespace {

constexpr std::size_t kNeutral = kIntentionTagCount;

std::string_view intention_name(std::size_t i) {
  return i == kNeutral ? "neutral" : to_string(static_cast<IntentionTag>(i));
}

double ratio(std::size_t a, std::size_t b) { return b == 0 ? 1.0 : static_cast<double>(a) / static_cast<double>(b); }

std::string kinds_text(const std::vector<SemanticKind>& kinds) {
  std::string out;
  for (auto k : kinds) out += (out.empty() ? "" : " ") + std::string(to_string(k));
  return out.empty() ? "-" : out;
}

}  // namespace

std::vector<LabelledSentence> load_labelled(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) fail("{}: cannot open the labelled set", path.string());
  std::vector<LabelledSentence> set;
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream stream(line);
    std::string field;
    while (std::getline(stream, field, '\t')) fields.push_back(field);
    if (fields.size() != 3)
      fail("{}: line {}: expected text<TAB>kinds<TAB>intention, got {} fields", path.string(),
           number, fields.size());
    LabelledSentence item;
    item.text = fields[0];
    item.line = number;
    std::stringstream kinds(fields[1]);
    std::string name;
    while (kinds >> name) {
      if (name == "-") continue;
      auto kind = semantic_kind_named(name);
      if (!kind) fail("{}: line {}: unknown semantic kind '{}'", path.string(), number, name);
      item.kinds.push_back(*kind);
    }
    if (fields[2] != "neutral") {
      auto tag = intention_tag_named(fields[2]);
      if (!tag) fail("{}: line {}: unknown intention '{}'", path.string(), number, fields[2]);
      item.intention = *tag;
    }
    set.push_back(std::move(item));
  }
  return set;
}

EvaluationReport evaluate(const std::vector<LabelledSentence>& set) {
  EvaluationReport report;
  for (const auto& item : set) {
    auto analysis = analyze_text(item.text);
    std::map<SemanticKind, int> expected, predicted;
    for (auto k : item.kinds) ++expected[k];
    std::vector<SemanticKind> got;
    for (const auto& tag : analysis.semantic) {
      if (tag.kind == SemanticKind::clip) continue;
      ++predicted[tag.kind];
      got.push_back(tag.kind);
    }
    bool semantic_ok = true;
    for (std::size_t k = 0; k < kSemanticKindCount; ++k) {
      auto kind = static_cast<SemanticKind>(k);
      int e = expected[kind], p = predicted[kind];
      auto& counts = report.per_kind[k];
      auto tp = static_cast<std::size_t>(std::min(e, p));
      counts.true_positives += tp;
      counts.false_positives += static_cast<std::size_t>(p) - tp;
      counts.false_negatives += static_cast<std::size_t>(e) - tp;
      semantic_ok &= e == p;
    }
    std::optional<IntentionTag> intention;
    double strongest = -1.0;
    for (const auto& sentence : analysis.sentences) {
      if (sentence.intention && sentence.intensity > strongest) {
        intention = sentence.intention;
        strongest = sentence.intensity;
      }
    }
    auto e = item.intention ? static_cast<std::size_t>(*item.intention) : kNeutral;
    auto p = intention ? static_cast<std::size_t>(*intention) : kNeutral;
    ++report.confusion[e][p];
    ++report.sentences;
    if (!semantic_ok || e != p)
      report.mistakes.push_back(fmt::format("line {}: {} | kinds {} (expected {}) | {} (expected {})",
                                            item.line, item.text, kinds_text(got),
                                            kinds_text(item.kinds), intention_name(p),
                                            intention_name(e)));
  }
  for (const auto& counts : report.per_kind) {
    report.semantic.true_positives += counts.true_positives;
    report.semantic.false_positives += counts.false_positives;
    report.semantic.false_negatives += counts.false_negatives;
  }
  return report;
}

double EvaluationReport::precision() const {
  return ratio(semantic.true_positives, semantic.true_positives + semantic.false_positives);
}
double EvaluationReport::recall() const {
  return ratio(semantic.true_positives, semantic.true_positives + semantic.false_negatives);
}
double EvaluationReport::intention_accuracy() const {
  std::size_t right = 0;
  for (std::size_t i = 0; i <= kNeutral; ++i) right += confusion[i][i];
  return ratio(right, sentences);
}
double EvaluationReport::neutral_untagged() const {
  std::size_t total = 0;
  for (auto n : confusion[kNeutral]) total += n;
  return ratio(confusion[kNeutral][kNeutral], total);
}

std::string format_report(const EvaluationReport& r, std::string_view title) {
  std::string out = fmt::format("### {}\n\n", title);
  out += fmt::format(
      "| sentences | semantic tags | precision | recall | intention accuracy | neutral untagged |\n"
      "|---|---|---|---|---|---|\n| {} | {} | {:.3f} | {:.3f} | {:.3f} | {:.3f} |\n\n",
      r.sentences, r.semantic.true_positives + r.semantic.false_negatives, r.precision(),
      r.recall(), r.intention_accuracy(), r.neutral_untagged());
  out += "| kind | expected | true pos. | false pos. | false neg. |\n|---|---|---|---|---|\n";
  for (std::size_t k = 0; k < kSemanticKindCount; ++k) {
    const auto& c = r.per_kind[k];
    if (c.true_positives + c.false_negatives + c.false_positives == 0) continue;
    out += fmt::format("| {} | {} | {} | {} | {} |\n", to_string(static_cast<SemanticKind>(k)),
                       c.true_positives + c.false_negatives, c.true_positives, c.false_positives,
                       c.false_negatives);
  }
  out += "\nIntention confusion (rows: labelled, columns: predicted)\n\n| |";
  for (std::size_t j = 0; j <= kNeutral; ++j) out += fmt::format(" {} |", intention_name(j));
  out += "\n|---|";
  for (std::size_t j = 0; j <= kNeutral; ++j) out += "---|";
  out += "\n";
  for (std::size_t i = 0; i <= kNeutral; ++i) {
    out += fmt::format("| **{}** |", intention_name(i));
    for (std::size_t j = 0; j <= kNeutral; ++j) out += fmt::format(" {} |", r.confusion[i][j]);
    out += "\n";
  }
  return out;
}

}  // namespace orate::text
