// Text analysis: words (English and segmented Mandarin), sentences and phrases, semantic gesture
// tags (24 kinds) and intention tags, all with byte offsets into the (clean) text. Times come
// later, when the pipeline maps the offsets onto the speech track's words.
//
//   auto markup = orate::text::parse_markup(user_text, "--text");
//   auto analysis = orate::text::analyze_text(markup);
//   for (const auto& tag : analysis.semantic) ... to_string(tag.kind), tag.begin, tag.end
//   for (const auto& intention : analysis.intentions) ... intention.tag, intention.intensity
//
// English intentions need the VADER lexicon, Mandarin words jieba's dictionary (lexicon.hpp);
// a text that needs a missing one throws orate::Error saying what to install.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "orate/text/markup.hpp"
#include "orate/text/tags.hpp"

namespace orate::text {

struct Word {
  std::string text;          // as written
  std::string folded;        // fold(text)
  std::size_t begin = 0;     // byte offsets in the text
  std::size_t end = 0;
  bool han = false;          // a Mandarin word (dictionary segmentation)
  bool all_caps = false;     // two or more letters, all upper case
  std::optional<long long> number;  // numerals, number words and ordinals
  bool ordinal = false;
  std::size_t phrase = 0;    // index into phrases
};

struct Phrase {
  std::string text;
  std::size_t begin = 0, end = 0;  // bytes, including its closing punctuation
  std::size_t first_word = 0, word_count = 0;
  std::size_t sentence = 0;
  std::optional<IntentionTag> intention;  // this phrase's own (or its sentence's) intention
  double intensity = 0.0;
};

struct Sentence {
  std::string text;
  std::size_t begin = 0, end = 0;
  std::size_t first_phrase = 0, phrase_count = 0;
  std::size_t first_word = 0, word_count = 0;
  bool question = false;     // ends with ? or ？, or a Mandarin question particle
  int exclamations = 0;      // ! and ！ at its end (up to 4 count)
  std::optional<IntentionTag> intention;  // nullopt: neutral
  double intensity = 0.0;    // [0, 1]
};

struct SemanticTag {
  SemanticKind kind = SemanticKind::one;
  std::string clip;          // SemanticKind::clip only
  std::size_t word = 0;      // the word carrying the stroke (index into words)
  std::size_t first_word = 0, word_count = 1;  // every word of the expression ("thank you")
  std::string text;          // the expression as written
  std::size_t begin = 0, end = 0;
  bool forced = false;       // from markup
};

struct IntentionSpan {
  IntentionTag tag = IntentionTag::happiness;
  double intensity = 0.0;    // [0, 1]
  std::size_t begin = 0, end = 0;
  std::size_t sentence = 0;
  bool forced = false;       // from markup
};

struct TextAnalysis {
  std::string text;
  std::string language;      // "cmn" when the text has Han characters, else "en-us"
  std::vector<Word> words;
  std::vector<Phrase> phrases;
  std::vector<Sentence> sentences;
  std::vector<SemanticTag> semantic;       // ordered by begin; a word carries at most one tag
  std::vector<IntentionSpan> intentions;   // ordered by begin; neutral text has none
  std::vector<MarkupPause> pauses;
};

struct TextOptions {
  std::size_t max_phrase_words = 12;  // longer phrases are cut into even parts; [2, 1000]
  std::size_t min_clause_words = 4;   // a conjunction starts a new phrase after this many words
};

// Invalid UTF-8 throws orate::Error; empty text gives an empty analysis.
TextAnalysis analyze_text(const Markup& markup, const TextOptions& options = {});
TextAnalysis analyze_text(std::string_view plain, const TextOptions& options = {});

}  // namespace orate::text
