#include "orate/pipeline/analyze.hpp"

#include <algorithm>
#include <cmath>

#include "orate/core/error.hpp"
#include "orate/core/log.hpp"
#include "orate/speech/phonemes.hpp"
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

// Markup removed, then the same checks as unmarked text; markup alone says so.
text::Markup prepare_text(const AnalyzeRequest& request) {
  auto markup = request.markup ? text::parse_markup(request.text, request.text_name)
                               : text::plain_text(request.text);
  markup.what = request.text_name;
  if (markup.any() && text::words_of(markup.text).empty())
    fail("{}: text has no words to speak once its markup is removed", request.text_name);
  text::check_text(markup.text, request.text_name, speech::kMaxTextBytes);
  return markup;
}

// Speech synthesised part by part between pauses, joined with the pauses' silence. Parts
// without words (only punctuation between two pauses) add nothing but their pause.
speech::SpeechTrack synthesize_with_pauses(const text::Markup& markup, const speech::TtsOptions& options,
                                           std::vector<TimedPause>& pauses) {
  const auto& clean = markup.text;
  auto sorted = markup.pauses;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.at < b.at; });
  speech::SpeechTrack out;
  out.language = options.language;
  out.audio.sample_rate = audio::kInternalSampleRate;
  const double rate = out.audio.sample_rate;
  auto now = [&] { return static_cast<double>(out.audio.samples.size()) / rate; };
  auto add_silence = [&](const text::MarkupPause& pause) {
    double start = now();
    out.audio.samples.resize(out.audio.samples.size() +
                             static_cast<std::size_t>(std::lround(pause.seconds * rate)), 0.0f);
    double end = now();
    if (!out.phonemes.empty() && out.phonemes.back().value.symbol == speech::kSilence)
      out.phonemes.back().end = end;
    else
      out.phonemes.push_back({{std::string(speech::kSilence), -1, -1}, start, end});
    pauses.push_back({pause.at, pause.seconds, start, end, true});
  };
  std::size_t part_begin = 0, next_pause = 0;
  auto speak = [&](std::size_t part_end) {
    auto part = std::string_view(clean).substr(part_begin, part_end - part_begin);
    if (text::words_of(part).empty()) return;
    auto track = speech::synthesize(part, options);
    const double offset = now();
    const int word_base = static_cast<int>(out.words.size());
    out.language = track.language;
    for (auto phoneme : track.phonemes) {
      phoneme.start += offset;
      phoneme.end += offset;
      if (phoneme.value.word >= 0) phoneme.value.word += word_base;
      if (phoneme.value.symbol == speech::kSilence && !out.phonemes.empty() &&
          out.phonemes.back().value.symbol == speech::kSilence) {
        out.phonemes.back().end = phoneme.end;
        continue;
      }
      out.phonemes.push_back(std::move(phoneme));
    }
    for (auto word : track.words) {
      word.start += offset;
      word.end += offset;
      word.value.text_begin += part_begin;
      word.value.text_end += part_begin;
      out.words.push_back(std::move(word));
    }
    out.audio.samples.insert(out.audio.samples.end(), track.audio.samples.begin(),
                             track.audio.samples.end());
  };
  while (next_pause < sorted.size()) {
    std::size_t at = sorted[next_pause].at;
    speak(at);
    while (next_pause < sorted.size() && sorted[next_pause].at == at) add_silence(sorted[next_pause++]);
    part_begin = at;
  }
  speak(clean.size());
  if (!out.phonemes.empty()) out.phonemes.back().end = now();
  speech::check_track(out);
  return out;
}

// Maps text byte spans onto the speech words that overlap them.
class TextTimes {
 public:
  explicit TextTimes(const speech::SpeechTrack& track) : track_(track) {
    phonemes_of_word_.resize(track.words.size());
    for (std::size_t p = 0; p < track.phonemes.size(); ++p) {
      int w = track.phonemes[p].value.word;
      if (w >= 0 && static_cast<std::size_t>(w) < track.words.size()) phonemes_of_word_[w].push_back(p);
    }
  }

  // Indices of speech words overlapping [begin, end).
  std::pair<std::size_t, std::size_t> words(std::size_t begin, std::size_t end) const {
    const auto& words = track_.words;
    auto first = std::partition_point(words.begin(), words.end(),
                                      [&](const auto& w) { return w.value.text_end <= begin; });
    auto last = first;
    while (last != words.end() && last->value.text_begin < end) ++last;
    return {static_cast<std::size_t>(first - words.begin()), static_cast<std::size_t>(last - words.begin())};
  }

  bool span(std::size_t begin, std::size_t end, Seconds& start, Seconds& stop) const {
    auto [a, b] = words(begin, end);
    if (a >= b) return false;
    start = track_.words[a].start;
    stop = track_.words[a].end;
    for (std::size_t w = a; w < b; ++w) {
      start = std::min(start, track_.words[w].start);
      stop = std::max(stop, track_.words[w].end);
    }
    return true;
  }

  // The stroke time of the text word [begin, end): its primary-stressed vowel, else its first
  // vowel, else the start of its first spoken word.
  std::optional<Seconds> stroke(std::size_t begin, std::size_t end) const {
    auto [a, b] = words(begin, end);
    if (a >= b) return std::nullopt;
    std::optional<Seconds> first_vowel;
    for (std::size_t w = a; w < b; ++w) {
      for (auto p : phonemes_of_word_[w]) {
        const auto& phoneme = track_.phonemes[p];
        const auto* info = speech::find_phoneme(phoneme.value.symbol);
        if (!info || info->phoneme_class != speech::PhonemeClass::vowel) continue;
        if (phoneme.value.stress == 1) return phoneme.start;
        if (!first_vowel) first_vowel = phoneme.start;
      }
    }
    return first_vowel ? *first_vowel : track_.words[a].start;
  }

 private:
  const speech::SpeechTrack& track_;
  std::vector<std::vector<std::size_t>> phonemes_of_word_;
};

TimedPhrase timed_span(const std::string& text, std::size_t begin, std::size_t end,
                       const TextTimes& times) {
  TimedPhrase out;
  out.text = text.substr(begin, end - begin);
  out.text_begin = begin;
  out.text_end = end;
  times.span(begin, end, out.start, out.end);
  return out;
}

// Phrases, cut at words where speech made them longer than max_seconds.
std::vector<TimedPhrase> timed_phrases(const text::TextAnalysis& analysis, const TextTimes& times,
                                       double max_seconds) {
  std::vector<TimedPhrase> out;
  for (const auto& phrase : analysis.phrases) {
    auto timed = timed_span(analysis.text, phrase.begin, phrase.end, times);
    timed.sentence = phrase.sentence;
    timed.intention = phrase.intention;
    timed.intensity = phrase.intensity;
    double duration = timed.end - timed.start;
    if (duration <= max_seconds || phrase.word_count < 2) {
      out.push_back(std::move(timed));
      continue;
    }
    auto parts = std::min<std::size_t>(static_cast<std::size_t>(std::ceil(duration / max_seconds)),
                                       phrase.word_count);
    std::size_t first = phrase.first_word;
    const std::size_t stop = phrase.first_word + phrase.word_count;
    for (std::size_t part = 1; part <= parts; ++part) {
      // The last word of this part: the first word that ends past the part's share of time.
      std::size_t last = stop - 1;
      if (part < parts) {
        double limit = timed.start + duration * static_cast<double>(part) / static_cast<double>(parts);
        for (std::size_t w = first; w + 1 < stop; ++w) {
          Seconds a = 0, b = 0;
          if (times.span(analysis.words[w].begin, analysis.words[w].end, a, b) && b >= limit) {
            last = w;
            break;
          }
        }
        last = std::min(last, stop - 1 - (parts - part));  // leave a word for each later part
      }
      std::size_t end = last + 1 == stop ? phrase.end : analysis.words[last].end;
      auto piece = timed_span(analysis.text, analysis.words[first].begin, end, times);
      piece.sentence = timed.sentence;
      piece.intention = timed.intention;
      piece.intensity = timed.intensity;
      out.push_back(std::move(piece));
      first = last + 1;
      if (first >= stop) break;
    }
  }
  return out;
}

void time_text(Analysis& analysis, double max_phrase_seconds) {
  const auto& text_analysis = analysis.text_analysis;
  TextTimes times(analysis.speech);
  analysis.phrases = timed_phrases(text_analysis, times, max_phrase_seconds);
  for (const auto& sentence : text_analysis.sentences) {
    auto timed = timed_span(text_analysis.text, sentence.begin, sentence.end, times);
    timed.intention = sentence.intention;
    timed.intensity = sentence.intensity;
    timed.sentence = analysis.sentences.size();
    analysis.sentences.push_back(std::move(timed));
  }
  for (const auto& tag : text_analysis.semantic) {
    TimedSemanticTag timed{tag, text_analysis.words[tag.word].text};
    timed.timed = times.span(tag.begin, tag.end, timed.start, timed.end);
    const auto& head = text_analysis.words[tag.word];
    timed.stroke = times.stroke(head.begin, head.end).value_or(timed.start);
    analysis.semantic.push_back(std::move(timed));
  }
  for (const auto& intention : text_analysis.intentions) {
    TimedIntention timed{intention, text_analysis.text.substr(intention.begin, intention.end - intention.begin)};
    timed.timed = times.span(intention.begin, intention.end, timed.start, timed.end);
    analysis.intentions.push_back(std::move(timed));
  }
}

// Silence after the last word up to tail_seconds past it: the audio padded, its phonemes ending
// in a pause that reaches the new end.
void add_tail(speech::SpeechTrack& speech, double tail_seconds) {
  if (speech.words.empty()) return;
  auto& audio = speech.audio;
  const auto wanted = static_cast<std::size_t>(
      std::ceil((speech.words.back().end + tail_seconds) * audio.sample_rate));
  if (wanted <= audio.samples.size()) return;
  audio.samples.resize(wanted, 0.0f);
  const double end = audio.duration();
  if (!speech.phonemes.empty() && speech.phonemes.back().value.symbol == "SIL")
    speech.phonemes.back().end = end;
  else
    speech.phonemes.push_back(
        {{"SIL", -1, -1}, speech.phonemes.empty() ? 0.0 : speech.phonemes.back().end, end});
}

// Silence before the first word of synthesised speech up to lead_seconds (the speech, its
// phonemes and words, and the markup's pauses all move later by the added time).
void lead_in(Analysis& analysis, double lead_seconds) {
  auto& speech = analysis.speech;
  if (speech.words.empty() || speech.words.front().start >= lead_seconds) return;
  auto& audio = speech.audio;
  const auto added = static_cast<std::size_t>(
      std::ceil((lead_seconds - speech.words.front().start) * audio.sample_rate));
  if (added == 0) return;
  const double shift = static_cast<double>(added) / audio.sample_rate;
  audio.samples.insert(audio.samples.begin(), added, 0.0f);
  for (auto& phoneme : speech.phonemes) phoneme.start += shift, phoneme.end += shift;
  for (auto& word : speech.words) word.start += shift, word.end += shift;
  if (!speech.phonemes.empty() && speech.phonemes.front().value.symbol == "SIL")
    speech.phonemes.front().start = 0.0;
  else
    speech.phonemes.insert(speech.phonemes.begin(), {{"SIL", -1, -1}, 0.0, shift});
  for (auto& pause : analysis.pauses)
    if (pause.timed) pause.start += shift, pause.end += shift;
}

}  // namespace

Analysis analyze(const AnalyzeRequest& request) {
  Analysis analysis;
  bool has_text = !request.text.empty();
  if (!has_text && !request.audio && !request.require_text)
    fail("nothing to analyse: give text, audio or both");
  if (!(request.max_phrase_seconds > 0.5 && request.max_phrase_seconds <= 60.0))
    fail("max phrase length {} s is out of range (0.5, 60]", request.max_phrase_seconds);
  text::Markup markup;
  if (has_text || request.require_text || !request.audio) markup = prepare_text(request);
  has_text = !markup.text.empty();
  analysis.text = markup.text;
  std::string language = request.language;
  if (language.empty()) language = has_text ? text::detect_language(markup.text) : "en-us";

  if (!request.audio) {
    auto tts = request.tts;
    tts.language = language;
    analysis.speech = markup.pauses.empty()
                          ? speech::synthesize(markup.text, tts)
                          : synthesize_with_pauses(markup, tts, analysis.pauses);
    analysis.source = SpeechSource::synthesized;
    check_option("analyze", "lead_seconds", request.lead_seconds, 0.0, 5.0);
    check_option("analyze", "tail_seconds", request.tail_seconds, 0.0, 5.0);
    lead_in(analysis, request.lead_seconds);
    add_tail(analysis.speech, request.tail_seconds);
  } else if (has_text) {
    auto options = request.align;
    options.language = language;
    auto aligned = speech::align(*request.audio, markup.text, options);
    analysis.speech = std::move(aligned.track);
    analysis.confidence = aligned.confidence;
    analysis.source = SpeechSource::aligned;
    if (!markup.pauses.empty())
      log::warn("{}: pauses in the markup shape synthesised speech only; the given audio keeps "
                "its own timing", request.text_name);
    for (const auto& pause : markup.pauses) analysis.pauses.push_back({pause.at, pause.seconds});
  } else {
    auto recognized = speech::recognize(*request.audio, {language});
    analysis.text = recognized.text;
    markup = text::plain_text(recognized.text);
    analysis.speech = std::move(recognized.alignment.track);
    analysis.confidence = recognized.alignment.confidence;
    analysis.source = recognized.text.empty() ? SpeechSource::audio_only : SpeechSource::recognized;
    if (analysis.speech.audio.samples.empty()) {
      analysis.speech.audio = audio::resample(*request.audio, audio::kInternalSampleRate);
    }
    analysis.speech.language = language;
  }
  analysis.text_analysis = text::analyze_text(markup, request.text_options);
  time_text(analysis, request.max_phrase_seconds);
  analysis.features = audio::extract_features(analysis.speech.audio, request.features);
  return analysis;
}

}  // namespace orate::pipeline
