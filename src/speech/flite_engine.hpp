// Private to speech/: flite (English) synthesis with its segment timings.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace orate::speech::detail {

struct FliteSegment {
  std::string phone;  // flite's lower-case ARPAbet ("pau", "ax", "hh", ...)
  double end = 0.0;   // seconds
  int token = -1;     // index of the flite token (a word of the input as flite split it), -1 for
                      // pauses
  int stress = -1;    // syllable stress (0/1) of the segment's syllable, -1 for pauses
};

struct FliteToken {
  std::string name;  // the input word as flite tokenised it (punctuation stripped)
};

struct FliteOutput {
  std::vector<short> samples;
  int sample_rate = 0;
  std::vector<FliteSegment> segments;
  std::vector<FliteToken> tokens;
};

// Voices: "slt" (female, default), "kal" (male). Throws orate::Error for another voice.
FliteOutput flite_synthesize(std::string_view text, const std::string& voice);
std::vector<std::string> flite_voices();

}  // namespace orate::speech::detail
