#include "orate/text/analysis.hpp"

#include "orate/core/error.hpp"
#include "orate/core/utf8.hpp"
#include "orate/text/tokenize.hpp"
#include "stages.hpp"

namespace orate::text {

namespace {

constexpr std::string_view kSemanticNames[] = {
    "one",  "two",   "three",   "four",    "five",     "left",     "right",  "up",
    "down", "forward", "backward", "self", "you",      "here",     "big",    "small",
    "yes",  "no",    "greeting", "farewell", "thanks", "question", "emphasis", "stop"};
constexpr std::string_view kIntentionNames[] = {"happiness", "sadness", "anger",   "fear",
                                                "surprise",  "disgust", "emphasis"};
static_assert(std::size(kSemanticNames) == kSemanticKindCount);
static_assert(std::size(kIntentionNames) == kIntentionTagCount);

}  // namespace

std::string_view to_string(SemanticKind kind) {
  auto i = static_cast<std::size_t>(kind);
  return i < kSemanticKindCount ? kSemanticNames[i] : "clip";
}

std::string_view to_string(IntentionTag tag) { return kIntentionNames[static_cast<std::size_t>(tag)]; }

std::optional<SemanticKind> semantic_kind_named(std::string_view name) {
  for (std::size_t i = 0; i < kSemanticKindCount; ++i)
    if (kSemanticNames[i] == name) return static_cast<SemanticKind>(i);
  return std::nullopt;
}

std::optional<IntentionTag> intention_tag_named(std::string_view name) {
  for (std::size_t i = 0; i < kIntentionTagCount; ++i)
    if (kIntentionNames[i] == name) return static_cast<IntentionTag>(i);
  return std::nullopt;
}

TextAnalysis analyze_text(const Markup& markup, const TextOptions& options) {
  if (options.max_phrase_words < 2 || options.max_phrase_words > 1000)
    fail("max_phrase_words {} is out of range [2, 1000]", options.max_phrase_words);
  if (auto bad = utf8::first_invalid(markup.text))
    fail("{}: invalid UTF-8 at byte {}", markup.what.empty() ? "text" : markup.what, *bad);
  TextAnalysis analysis;
  analysis.text = markup.text;
  analysis.language = detect_language(markup.text);
  auto stream = detail::scan(analysis.text);
  analysis.words = std::move(stream.words);
  detail::build_structure(analysis.text, stream.marks, options, analysis);
  detail::tag_semantics(markup, analysis);
  detail::tag_intentions(markup, analysis);
  analysis.pauses = markup.pauses;
  return analysis;
}

TextAnalysis analyze_text(std::string_view plain, const TextOptions& options) {
  return analyze_text(plain_text(plain), options);
}

}  // namespace orate::text
