// Inline markup (docs/markup.md): stripped from the text before speech, kept as forced tags.
//
//   auto markup = orate::text::parse_markup("Look [gesture:left]there. [pause 400ms] *Now*!", "--text");
//   markup.text      // "Look there.  Now!"  (what is spoken; every offset below is into it)
//   markup.gestures  // {left at the offset of "there"}
//
//   [gesture:KIND]          the next word gets a semantic tag KIND (one of the 24 kinds), or a named
//                           clip of the motion database ([gesture:wave_big])
//   [emotion:TAG] [emotion:TAG 0.7]   intention TAG (or neutral) with that intensity (default 0.7)
//                           until [/emotion] or the end of the sentence
//   [pause 400ms] [pause 1.5s]        a pause in the speech; <break time="400ms"/>, <break/> alike
//   *word*  <emphasis>word</emphasis> emphasis on the words inside
//   \[ \* \< \\                       literal characters
// Unknown or malformed markup, unbalanced * or <emphasis>, and [/emotion] without an opening tag
// throw orate::Error naming the input, the markup and its byte offset in the input.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "orate/text/tags.hpp"

namespace orate::text {

struct MarkupPause {
  std::size_t source = 0;  // byte offset of the markup in the input, for messages
  std::size_t at = 0;      // byte offset in the clean text
  double seconds = 0.0;    // (0, 10]
};

struct MarkupGesture {
  std::size_t source = 0;  // byte offset of the markup in the input, for messages
  std::size_t at = 0;      // applies to the first word starting at or after this offset
  SemanticKind kind = SemanticKind::clip;
  std::string clip;        // for SemanticKind::clip
};

struct MarkupEmotion {
  std::size_t source = 0;  // byte offset of the markup in the input, for messages
  std::size_t begin = 0;   // clean-text span it covers
  std::size_t end = 0;     // until [/emotion]; unclosed: npos, i.e. to the end of its sentence
  std::optional<IntentionTag> tag;  // nullopt: [emotion:neutral], no intention here
  double intensity = 0.7;
};

struct MarkupEmphasis {
  std::size_t source = 0;  // byte offset of the markup in the input, for messages
  std::size_t begin = 0;
  std::size_t end = 0;
};

struct Markup {
  std::string text;        // the clean text
  std::string what;        // the input's name, for messages ("--text", a file name)
  std::vector<MarkupPause> pauses;
  std::vector<MarkupGesture> gestures;
  std::vector<MarkupEmotion> emotions;
  std::vector<MarkupEmphasis> emphases;
  bool any() const {
    return !pauses.empty() || !gestures.empty() || !emotions.empty() || !emphases.empty();
  }
};

// Throws orate::Error ("WHAT: ... at byte N") for invalid UTF-8 and bad markup.
Markup parse_markup(std::string_view input, std::string_view what);

// The text as it is, without markup (--no-markup).
Markup plain_text(std::string_view input);

}  // namespace orate::text
