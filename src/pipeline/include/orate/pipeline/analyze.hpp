// The speech front end as one call: text and/or audio in, timed phonemes, words, phrases,
// semantic gesture tags, intentions and per-frame audio features out. `orate analyze`,
// `orate tts` and `orate align` are thin over it. The text may carry inline markup
// (docs/markup.md); what is spoken and aligned is the text without it, and every offset in the
// result is into that clean text.
//
//   orate::pipeline::AnalyzeRequest request;
//   request.text = "Hello, I have [gesture:three]three ideas. [pause 400ms] *Listen*.";
//   auto analysis = orate::pipeline::analyze(request);
//   orate::write_text_file("timeline.json", orate::pipeline::to_json(analysis).dump(2));
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

#include "orate/audio/features.hpp"
#include "orate/speech/align.hpp"
#include "orate/speech/tts.hpp"
#include "orate/text/analysis.hpp"

namespace orate::pipeline {

enum class SpeechSource {
  synthesized,  // text only: TTS
  aligned,      // audio + transcript: forced alignment
  recognized,   // English audio only: recognition, then alignment
  audio_only,   // other audio without a transcript: features only, no words
};
std::string_view to_string(SpeechSource source);

struct AnalyzeRequest {
  std::string text;                   // may be empty when audio is given; may carry markup
  std::string text_name = "text";     // names the text in error messages ("--text", a file)
  bool markup = true;                 // false: the text is taken literally (no [..], *, <..>)
  bool require_text = false;          // check the text even when it is empty (it was given)
  std::optional<audio::AudioBuffer> audio;
  std::string language;               // espeak code; empty = detect from the text (en-us, cmn)
  speech::TtsOptions tts;             // language is overridden by `language`
  speech::AlignOptions align;         // language is overridden by `language`
  audio::FeatureOptions features;     // fps etc.
  text::TextOptions text_options;     // phrase length in words
  double max_phrase_seconds = 5.0;    // longer spoken phrases are cut at words; (0.5, 60]
  // Synthesised speech: silence before its first word where it starts sooner, and after its last
  // word where it ends sooner, so the body starts at rest and prepares its first gesture from
  // there, and returns to rest after the last word (issue 18, item 4; body::SynthesisOptions'
  // rest hold and blend fit in the tail); [0, 5] s each. Defaults 0.5: every command that
  // speaks text (tts, analyze, animate, render, say) gives the same timing. Given audio keeps
  // its own. The live server's pieces, which run on into each other, use 0.
  double lead_seconds = 0.5;
  double tail_seconds = 0.5;
};

// Text spans with the time the speech gives them: the union of the speech words they overlap
// (start = end = 0 when no spoken word falls inside, e.g. audio alone).
struct TimedPhrase {
  std::string text;
  std::size_t text_begin = 0;
  std::size_t text_end = 0;
  Seconds start = 0.0;
  Seconds end = 0.0;
  std::size_t sentence = 0;
  std::optional<text::IntentionTag> intention;
  double intensity = 0.0;
};

struct TimedSemanticTag {
  text::SemanticTag tag;
  std::string word;           // the word carrying the stroke
  Seconds start = 0.0, end = 0.0;
  Seconds stroke = 0.0;       // start of the stroke word's primary-stressed vowel (else its
                              // first vowel, else the word's start): where the gesture peaks
  bool timed = false;         // false when no spoken word covers the tag
};

struct TimedIntention {
  text::IntentionSpan intention;
  std::string text;
  Seconds start = 0.0, end = 0.0;
  bool timed = false;
};

struct TimedPause {
  std::size_t text_offset = 0;
  double seconds = 0.0;       // asked for
  Seconds start = 0.0, end = 0.0;  // the silence in the synthesised speech
  bool timed = false;         // false when the speech was given (alignment): no silence added
};

struct Analysis {
  std::string text;
  SpeechSource source = SpeechSource::synthesized;
  double confidence = 1.0;  // alignment confidence; 1 for synthesised speech
  speech::SpeechTrack speech;
  text::TextAnalysis text_analysis;
  std::vector<TimedPhrase> phrases;
  std::vector<TimedPhrase> sentences;
  std::vector<TimedSemanticTag> semantic;
  std::vector<TimedIntention> intentions;
  std::vector<TimedPause> pauses;
  audio::Features features;
};

// Throws orate::Error for bad markup, text with nothing to say once markup is removed, and
// whatever synthesis, alignment or recognition refuse.
Analysis analyze(const AnalyzeRequest& request);

struct JsonOptions {
  bool frame_features = true;      // per-frame rms, f0, voicing, onset strength
  bool spectral_features = false;  // per-frame log-mel and MFCC with their statistics (large)
};

// The timeline JSON of DESIGN.md (docs/timeline-json.md): duration, language, phonemes, words,
// phrases, semantic, intentions, plus source, confidence, sentences, pauses and features.
nlohmann::ordered_json to_json(const Analysis& analysis, const JsonOptions& options = {});

}  // namespace orate::pipeline
