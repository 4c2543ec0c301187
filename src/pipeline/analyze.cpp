#include "orate/pipeline/analyze.hpp"

#include <algorithm>

#include "orate/core/error.hpp"
#include "orate/text/tokenize.hpp"

namespace orate::pipeline {

std::string_view to_string(SpeechSource source) {
  switch (source) {
    case SpeechSource::synthesized: return "tts";
    case SpeechSource::aligned: return "alignment";
    case SpeechSource::recognized: return "recognition";
    case SpeechSource::audio_only: return "audio";
  }
  return "tts";
}

namespace {

std::vector<TimedPhrase> timed_phrases(std::string_view text, const speech::SpeechTrack& track) {
  std::vector<TimedPhrase> out;
  for (const auto& phrase : text::split_phrases(text)) {
    TimedPhrase timed{phrase.text, phrase.begin, phrase.end, 0.0, 0.0};
    bool any = false;
    for (const auto& word : track.words) {
      if (word.value.text_begin >= phrase.begin && word.value.text_begin < phrase.end) {
        timed.start = any ? std::min(timed.start, word.start) : word.start;
        timed.end = std::max(timed.end, word.end);
        any = true;
      }
    }
    if (any) out.push_back(std::move(timed));
  }
  return out;
}

}  // namespace

Analysis analyze(const AnalyzeRequest& request) {
  Analysis analysis;
  analysis.text = request.text;
  bool has_text = !request.text.empty();
  if (!has_text && !request.audio) fail("nothing to analyse: give text, audio or both");
  std::string language = request.language;
  if (language.empty()) language = has_text ? text::detect_language(request.text) : "en-us";

  if (!request.audio) {
    auto tts = request.tts;
    tts.language = language;
    analysis.speech = speech::synthesize(request.text, tts);
    analysis.source = SpeechSource::synthesized;
  } else if (has_text) {
    auto options = request.align;
    options.language = language;
    auto aligned = speech::align(*request.audio, request.text, options);
    analysis.speech = std::move(aligned.track);
    analysis.confidence = aligned.confidence;
    analysis.source = SpeechSource::aligned;
  } else {
    auto recognized = speech::recognize(*request.audio, {language});
    analysis.text = recognized.text;
    analysis.speech = std::move(recognized.alignment.track);
    analysis.confidence = recognized.alignment.confidence;
    analysis.source = recognized.text.empty() ? SpeechSource::audio_only : SpeechSource::recognized;
    if (analysis.speech.audio.samples.empty()) {
      analysis.speech.audio = request.audio->sample_rate == audio::kInternalSampleRate
                                  ? *request.audio
                                  : audio::resample(*request.audio, audio::kInternalSampleRate);
    }
    analysis.speech.language = language;
  }
  analysis.phrases = timed_phrases(analysis.text, analysis.speech);
  analysis.features = audio::extract_features(analysis.speech.audio, request.features);
  return analysis;
}

}  // namespace orate::pipeline
