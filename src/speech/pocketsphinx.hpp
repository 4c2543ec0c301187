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
  // Acoustic log-likelihood (nats) per 10 ms frame of the aligned path, relative to the best
  // senone of the whole model in each frame: 0 at best, higher = better fit. On the shared TTS
  // sample: right transcript -5.7; two of 22 words wrong -6.6; transcripts of other sentences
  // -11.0 to -12.6; one word for 9 s of speech -12.6; reversed word order -10.4. espeak-ng
  // sentences with their own phonemes: -6.3 to -9.3.
  double mean_frame_score = 0.0;
};

// Phone-level forced alignment with a linear grammar of the given words' phones, optional
// silence between words. Phones may carry stress digits ("AH0"); a word without phones gets
// no entries. Audio must be at 16 kHz. Boundaries carry a constant +13 ms correction of the
// decoder's early bias (mean error after it: 16.0 ms on espeak-ng speech, 15.8 ms against
// Gentle). Returns nullopt for empty audio or when no path through the whole transcript
// survives even the widest beam (audio too short for it, or far from it). Throws orate::Error on
// a wrong sample rate, an unknown phone, or a missing model. Thread-safe; about 0.05-0.07 s per
// second of audio on one core.
std::optional<AcousticAlignment> align_phones(const audio::AudioBuffer& audio,
                                              const std::vector<WordToAlign>& words);

// Recognised words (lower case, fillers and <s></s> removed) with the en-us language model.
// Audio must be at 16 kHz; empty audio gives no words. Thread-safe; about 0.15 s per second of
// audio, plus 0.2-0.4 s the first time (loading the language model).
std::vector<std::string> recognize_words(const audio::AudioBuffer& audio);

}  // namespace orate::speech::detail
