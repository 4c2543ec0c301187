// The speech front end's output: what every downstream stage reads.
//
//   auto track = orate::speech::synthesize("Hello there.", {});
//   for (const auto& p : track.phonemes) ... p.value.symbol, p.start, p.end
//   for (const auto& w : track.words) ... w.value.text, w.value.text_begin
#pragma once

#include <cstddef>
#include <string>

#include "orate/audio/audio.hpp"
#include "orate/core/timeline.hpp"

namespace orate::speech {

struct Phoneme {
  std::string symbol;  // canonical inventory symbol (phonemes.hpp); "SIL" for pauses
  int stress = -1;     // -1 unknown/none, 0 unstressed, 1 primary, 2 secondary
  int word = -1;       // index into the words timeline, -1 for pauses
};

struct Word {
  std::string text;            // as written in the input
  std::size_t text_begin = 0;  // byte offsets of the word in the input text
  std::size_t text_end = 0;
};

// Phonemes cover [0, duration] without gaps (pauses are SIL); words are ordered and do not
// overlap; each word's span is the union of its phonemes'.
struct SpeechTrack {
  std::string language;  // espeak language code: "en-us", "cmn", ...
  audio::AudioBuffer audio;
  Timeline<Phoneme> phonemes;
  Timeline<Word> words;
};

// Checks the invariants above; throws orate::Error describing the first violation. Tests and
// stage boundaries call it.
void check_track(const SpeechTrack& track);

}  // namespace orate::speech
