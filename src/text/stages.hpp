// Private: the stages of analyze_text, in order.
#pragma once

#include <string_view>

#include "orate/text/analysis.hpp"
#include "segment.hpp"

namespace orate::text::detail {

// Sentences, then phrases (punctuation, conjunctions, the length limit); sets Word::phrase.
void build_structure(std::string_view text, const std::vector<Mark>& marks,
                     const TextOptions& options, TextAnalysis& analysis);

// Semantic tags from the lexicons and context rules (semantic.cpp), then markup gestures and
// emphasis; a word carries at most one tag.
void tag_semantics(const Markup& markup, TextAnalysis& analysis);

// Intentions per sentence and phrase (intention.cpp), then markup emotions.
void tag_intentions(const Markup& markup, TextAnalysis& analysis);

// Negators and their scope, shared by both taggers: true when word i is in the scope of a
// negation (up to three words back within its phrase, or a 不/没 prefix of a Mandarin word).
std::vector<bool> negation_scope(const TextAnalysis& analysis);

bool is_negator(const Word& word);

}  // namespace orate::text::detail
