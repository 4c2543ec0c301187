// Private: the lexicons the project writes itself (semantic_tables.cpp, emotion_tables.cpp).
// English keys are folded words separated by single spaces; Mandarin keys are the characters of
// one or more consecutive segmented words.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "orate/text/tags.hpp"

namespace orate::text::detail {

// Context rules for ambiguous words (semantic.cpp).
enum class Rule : std::uint8_t {
  always,
  direction,       // left/right as a direction, not "he left", "you're right"
  up,              // not a completive particle ("give up", "up to you")
  down,            // not "shut down", "let down"
  back,            // not the body part ("my back")
  one,             // the numeral, not the pronoun ("this one")
  second,          // the ordinal, not the unit of time ("wait a second")
  standalone,      // only as a phrase of its own ("Sure.", "Of course!", "对。")
  phrase_initial,  // only at the start of a phrase, after "please/just/now" at most ("Wait, ...")
  wh_question,     // question words in a question, or opening one ("What is this")
  question_particle,  // 吗/呢 ending a sentence
  intensifier,     // "so" before what it intensifies ("so big", not "so we left")
};

struct SemanticEntry {
  std::string_view key;
  SemanticKind kind = SemanticKind::one;
  Rule rule = Rule::always;
  std::uint8_t head = 0;  // which word of a multiword key carries the stroke
  bool block = false;     // a fixed expression that carries no tag ("you're welcome")
};

std::span<const SemanticEntry> english_semantic_entries();
std::span<const SemanticEntry> mandarin_semantic_entries();

// Kinds a negation cancels: "not big" is no big gesture, "don't stop" no stop gesture.
bool negation_cancels(SemanticKind kind);

struct EmotionEntry {
  std::string_view key;
  IntentionTag tag = IntentionTag::happiness;
  float weight = 1.0f;  // evidence for the tag; ~1 for a clear emotion word
};
std::span<const EmotionEntry> english_emotion_entries();
std::span<const EmotionEntry> mandarin_emotion_entries();

struct Booster {
  std::string_view key;
  float scalar = 0.0f;  // added to the next emotion word's weight (VADER's B_INCR 0.293)
};
std::span<const Booster> english_boosters();
std::span<const Booster> mandarin_boosters();

std::span<const std::string_view> english_negators();
std::span<const std::string_view> mandarin_negators();
std::span<const std::string_view> english_contrasts();  // "but": weight shifts to what follows
std::span<const std::string_view> mandarin_contrasts();
// Words that mark emphasis by their meaning ("important", "must", "重要").
std::span<const std::string_view> english_emphasis_words();
std::span<const std::string_view> mandarin_emphasis_words();

}  // namespace orate::text::detail
