// Private to speech/: a thread-safe wrapper over espeak-ng's synthesis and phonemisation (the
// library keeps global state, so every call holds one lock).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace orate::speech::detail {

struct EspeakEvent {
  enum class Kind { word, phoneme, end };
  Kind kind;
  int sample = 0;         // position in the output audio (samples at sample_rate)
  int text_position = 0;  // 0-based code point index into the text
  int length = 0;         // word length in code points (word events)
  std::string mnemonic;   // phoneme events
};

struct EspeakOutput {
  std::vector<short> samples;
  int sample_rate = 0;
  std::vector<EspeakEvent> events;
};

struct EspeakPhone {
  std::string mnemonic;
  int stress = -1;  // 1 primary ('), 2 secondary (,), -1 none marked
};

// Language codes espeak-ng has voices for ("en-us", "cmn", ...), sorted.
std::vector<std::string> espeak_languages();
// Voice variants ("f3", "m1", "klatt", ...), sorted.
std::vector<std::string> espeak_variants();

// Throws orate::Error for an unknown language or variant.
EspeakOutput espeak_synthesize(std::string_view text, const std::string& language,
                               const std::string& variant, int rate_wpm, int pitch);

// espeak's phonemes for a piece of text, one list per word it finds.
std::vector<std::vector<EspeakPhone>> espeak_phonemize(std::string_view text,
                                                       const std::string& language);

}  // namespace orate::speech::detail
