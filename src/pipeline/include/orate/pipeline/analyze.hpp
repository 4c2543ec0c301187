// The speech front end as one call: text and/or audio in, timed phonemes, words, phrases and
// per-frame audio features out. `orate analyze`, `orate tts` and `orate align` are thin over it.
//
//   orate::pipeline::AnalyzeRequest request;
//   request.text = "Hello, I have three ideas.";       // no audio: speech is synthesised
//   auto analysis = orate::pipeline::analyze(request);
//   orate::write_text_file("timeline.json", orate::pipeline::to_json(analysis).dump(2));
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

#include "orate/audio/features.hpp"
#include "orate/speech/align.hpp"
#include "orate/speech/tts.hpp"

namespace orate::pipeline {

enum class SpeechSource {
  synthesized,  // text only: TTS
  aligned,      // audio + transcript: forced alignment
  recognized,   // English audio only: recognition, then alignment
  audio_only,   // other audio without a transcript: features only, no words
};
std::string_view to_string(SpeechSource source);

struct AnalyzeRequest {
  std::string text;                   // may be empty when audio is given
  std::optional<audio::AudioBuffer> audio;
  std::string language;               // espeak code; empty = detect from the text (en-us, cmn)
  speech::TtsOptions tts;             // language is overridden by `language`
  speech::AlignOptions align;         // language is overridden by `language`
  audio::FeatureOptions features;     // fps etc.
};

struct TimedPhrase {
  std::string text;
  std::size_t text_begin = 0;
  std::size_t text_end = 0;
  Seconds start = 0.0;
  Seconds end = 0.0;
};

struct Analysis {
  std::string text;
  SpeechSource source = SpeechSource::synthesized;
  double confidence = 1.0;  // alignment confidence; 1 for synthesised speech
  speech::SpeechTrack speech;
  std::vector<TimedPhrase> phrases;
  audio::Features features;
};

Analysis analyze(const AnalyzeRequest& request);

struct JsonOptions {
  bool frame_features = true;      // per-frame rms, f0, voicing, onset strength
  bool spectral_features = false;  // per-frame log-mel and MFCC with their statistics (large)
};

// The timeline JSON of DESIGN.md: duration, language, phonemes, words, phrases, semantic,
// intentions, plus source, confidence and features.
nlohmann::ordered_json to_json(const Analysis& analysis, const JsonOptions& options = {});

}  // namespace orate::pipeline
