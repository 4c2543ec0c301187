// Forced alignment of speech with its transcript, and recognition of speech without one.
//
//   auto speech = orate::audio::load_audio("take.wav");
//   auto result = orate::speech::align(speech, "Nice to meet you all.", {});
//   if (result.confidence < 0.5) warn(...);
//
// English goes through pocketsphinx's acoustic model with a phone grammar built from the
// transcript; every other espeak language (and English when asked) through dynamic time warping
// against espeak's rendering of the transcript, carrying espeak's phoneme boundaries through the
// warp path.
#pragma once

#include <string>
#include <string_view>

#include "orate/speech/speech_track.hpp"

namespace orate::speech {

enum class AlignMethod {
  automatic,  // acoustic for English, dtw otherwise
  acoustic,   // pocketsphinx phone grammar (English only)
  dtw,        // MFCC dynamic time warping against synthetic speech (any espeak language)
};

struct AlignOptions {
  std::string language = "en-us";
  AlignMethod method = AlignMethod::automatic;
  // Below this the transcript is taken not to match the audio: align() throws (strict) or warns.
  double min_confidence = 0.5;  // [0, 1]
  bool strict = true;
};

// Longest audio one call aligns (seconds); align longer recordings phrase by phrase.
inline constexpr Seconds kMaxAlignSeconds = 600.0;

struct Alignment {
  SpeechTrack track;        // phonemes and words (audio is the input audio)
  double confidence = 0.0;  // [0, 1]: how well the transcript explains the audio
  AlignMethod method = AlignMethod::automatic;  // the method used (never automatic)
};

Alignment align(const audio::AudioBuffer& audio, std::string_view transcript,
                const AlignOptions& options = {});

struct RecognizeOptions {
  std::string language = "en-us";  // only English has a recogniser
};

struct Recognition {
  std::string text;     // recognised words, space-separated, lower case
  Alignment alignment;  // the words aligned back onto the audio
};

// English: pocketsphinx with the en-us language model, then align(). Other languages: no words
// (empty text, empty timelines), so downstream stages work from the audio alone.
Recognition recognize(const audio::AudioBuffer& audio, const RecognizeOptions& options = {});

std::string_view to_string(AlignMethod method);

}  // namespace orate::speech
