// What the upper-face, eye and expression layers read from the text analysis, already timed on
// the speech's clock. pipeline::animate() builds it from the Analysis; tests build it by hand.
//
//   orate::face::FaceCues cues;
//   cues.phrases.push_back({.start = 0.1, .end = 1.4, .sentence = 0, .question = false});
//   cues.intentions.push_back({.group = "happiness", .intensity = 0.8, .start = 0.1, .end = 1.4});
//   cues.emphasis.push_back(0.6);  // stroke of an emphasised word
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "orate/core/timeline.hpp"

namespace orate::face {

struct PhraseCue {
  Seconds start = 0.0, end = 0.0;  // its first word's start, its last word's end
  std::size_t sentence = 0;
  bool question = false;  // the phrase ends a question
};

// A span to be shown by an expression of `group` (an intention tag: happiness sadness anger fear
// surprise disgust emphasis; or a conversational group of the library: question, thinking, ...).
struct ExpressionCue {
  std::string group;
  double intensity = 0.0;  // [0, 1]
  Seconds start = 0.0, end = 0.0;
  bool forced = false;          // from markup: placed at exactly this intensity
  bool conversational = false;  // from the conversation rules, not from an intention tag
};

struct FaceCues {
  std::vector<PhraseCue> phrases;         // in time order
  std::vector<ExpressionCue> intentions;  // in time order; neutral text has none
  std::vector<Seconds> emphasis;          // strokes of emphasised words
  std::vector<Seconds> yes;               // strokes of "yes"-kind words (agreement)
  struct Pause {
    Seconds start = 0.0, end = 0.0;
  };
  std::vector<Pause> pauses;  // silences between phrases (markup pauses, long gaps)
};

}  // namespace orate::face
