// The tag vocabularies of DESIGN.md: 24 semantic gesture kinds and 7 intention tags.
//
//   auto kind = orate::text::semantic_kind_named("left");   // SemanticKind::left
//   orate::text::to_string(orate::text::IntentionTag::fear); // "fear"
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace orate::text {

enum class SemanticKind {
  one, two, three, four, five,
  left, right, up, down, forward, backward,
  self, you, here,
  big, small,
  yes, no,
  greeting, farewell, thanks,
  question, emphasis, stop,
  clip,  // only from markup: [gesture:NAME] naming a clip of the motion database
};
inline constexpr std::size_t kSemanticKindCount = 24;  // clip is not one of them

enum class IntentionTag { happiness, sadness, anger, fear, surprise, disgust, emphasis };
inline constexpr std::size_t kIntentionTagCount = 7;

std::string_view to_string(SemanticKind kind);
std::string_view to_string(IntentionTag tag);
// One of the 24 names (not "clip"), else nullopt.
std::optional<SemanticKind> semantic_kind_named(std::string_view name);
std::optional<IntentionTag> intention_tag_named(std::string_view name);

}  // namespace orate::text
