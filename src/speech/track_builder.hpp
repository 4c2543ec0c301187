// Private to speech/: turns an engine's stream of timed phonemes into a SpeechTrack that keeps
// the invariants of speech_track.hpp, and repairs what engines get wrong about words.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "orate/speech/speech_track.hpp"
#include "orate/text/tokenize.hpp"

namespace orate::speech::detail {

class TrackBuilder {
 public:
  explicit TrackBuilder(Seconds duration) : duration_(duration) {}

  // Starts a segment at `start` (the previous one ends there). No symbols = a pause. Several
  // symbols (an engine's diphthong + r, say) share the segment equally. `token` indexes the
  // word tokens of the text, -1 for none.
  void push(std::vector<std::string_view> symbols, Seconds start, int token, int stress = -1);

  // `expected[t]` (optional, may be empty) is the token's phonemes as the engine's own
  // phonemiser gives them, with `stresses[t]`: used to split a segment group that the engine
  // attached to one word but that spans several ("on the" arrives as one word event from
  // espeak), and to mark stress where the timed stream has none.
  SpeechTrack finish(std::string language, const std::vector<text::Token>& tokens,
                     const std::vector<std::vector<std::string_view>>& expected,
                     const std::vector<std::vector<int>>& stresses);

 private:
  struct Segment {
    std::vector<std::string> symbols;
    Seconds start;
    int token;
    int stress;
  };
  Seconds duration_;
  std::vector<Segment> segments_;
};

}  // namespace orate::speech::detail
