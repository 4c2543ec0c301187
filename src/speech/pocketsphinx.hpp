// Private to speech/: the pocketsphinx acoustic aligner and recogniser (English, en-us model).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "orate/audio/audio.hpp"
#include "orate/core/timeline.hpp"

namespace orate::speech::detail {

// Folder holding en-us/ (acoustic model), cmudict-en-us.dict and en-us.lm.bin. The environment
// variable ORATE_POCKETSPHINX_MODEL_DIR overrides the path found at build time.
std::string pocketsphinx_model_dir();

// The CMU pronouncing dictionary shipped with the model. Words are looked up lower-cased;
// pronunciations are ARPAbet with stress digits ("HH AH0 L OW1"), alternatives in file order.
class CmuDictionary {
 public:
  static const CmuDictionary& instance();  // loaded once, thread-safe
  std::vector<std::vector<std::string>> lookup(std::string_view word) const;
  std::size_t size() const { return entries_.size(); }

 private:
  CmuDictionary();
  std::unordered_map<std::string, std::vector<std::vector<std::string>>> entries_;
};

// One word to align and its phones (canonical symbols, no stress digits: "HH AH L OW").
struct WordToAlign {
  std::vector<std::string> phones;
};

struct AlignedPhone {
  std::string symbol;  // canonical symbol, or "SIL" for silence/noise between words
  int word = -1;       // index into the words given, -1 for SIL
  Seconds start = 0.0;
  Seconds end = 0.0;
};

struct AcousticAlignment {
  std::vector<AlignedPhone> phones;  // contiguous, covering [0, audio duration]
  double mean_frame_score = 0.0;     // acoustic log-likelihood per 10 ms frame (higher = better)
};

// Phone-level forced alignment with a linear grammar of the given words' phones, optional
// silence between words. Audio must be at 16 kHz. Returns nullopt when the decoder finds no path
// (the transcript cannot be fitted to the audio at all). Throws orate::Error on setup failure.
std::optional<AcousticAlignment> align_phones(const audio::AudioBuffer& audio,
                                              const std::vector<WordToAlign>& words);

// Recognised words (lower case, fillers and <s></s> removed) with the en-us language model.
std::vector<std::string> recognize_words(const audio::AudioBuffer& audio);

}  // namespace orate::speech::detail
