#include "orate/speech/tts.hpp"

#include <algorithm>
#include <cctype>

#include "espeak_engine.hpp"
#include "flite_engine.hpp"
#include "orate/core/strings.hpp"
#include "orate/core/error.hpp"
#include "orate/core/utf8.hpp"
#include "orate/speech/phonemes.hpp"
#include "orate/text/tokenize.hpp"
#include "track_builder.hpp"

namespace orate::speech {

namespace {

audio::AudioBuffer to_internal_rate(const std::vector<short>& samples, int rate) {
  audio::AudioBuffer buffer;
  buffer.sample_rate = rate;
  buffer.samples.resize(samples.size());
  std::transform(samples.begin(), samples.end(), buffer.samples.begin(),
                 [](short s) { return static_cast<float>(s) / 32768.0f; });
  return audio::resample(buffer, audio::kInternalSampleRate);
}

// Code point index of every word token's start, so espeak's character positions map to tokens.
std::vector<std::size_t> token_code_points(std::string_view text,
                                           const std::vector<text::Token>& tokens) {
  std::vector<std::size_t> starts;
  auto cps = utf8::decode(text);
  std::size_t cp = 0;
  for (const auto& token : tokens) {
    while (cp < cps.size() && cps[cp].offset < token.begin) ++cp;
    starts.push_back(cp);
  }
  return starts;
}

SpeechTrack synthesize_espeak(std::string_view text, const TtsOptions& options,
                              const std::vector<text::Token>& tokens) {
  auto output = detail::espeak_synthesize(text, options.language, options.voice, options.rate_wpm,
                                          options.pitch);
  if (output.samples.empty()) fail("espeak-ng produced no audio for the text");
  const double rate = output.sample_rate;
  const double duration = static_cast<double>(output.samples.size()) / rate;
  auto token_starts = token_code_points(text, tokens);

  detail::TrackBuilder builder(duration);
  int token = -1;
  for (const auto& event : output.events) {
    double time = event.sample / rate;
    switch (event.kind) {
      case detail::EspeakEvent::Kind::word: {
        // The token at the event's position; never backwards (a number read as several words
        // repeats its position).
        auto it = std::upper_bound(token_starts.begin(), token_starts.end(),
                                   static_cast<std::size_t>(event.text_position));
        int at = it == token_starts.begin() ? 0 : static_cast<int>(it - token_starts.begin()) - 1;
        token = std::max(token, at);
        break;
      }
      case detail::EspeakEvent::Kind::phoneme: {
        bool pause = event.mnemonic.starts_with("_") && event.mnemonic != "_|";
        auto symbols = from_espeak(event.mnemonic, options.language);
        if (symbols.empty() && !pause) break;  // a marker with no duration of its own
        builder.push(pause ? std::vector<std::string_view>{} : symbols, time, pause ? -1 : token);
        break;
      }
      case detail::EspeakEvent::Kind::end:
        builder.push({}, time, -1);
        break;
    }
  }
  std::vector<std::vector<std::string_view>> expected(tokens.size());
  std::vector<std::vector<int>> stresses(tokens.size());
  for (std::size_t t = 0; t < tokens.size(); ++t) {
    for (const auto& word : detail::espeak_phonemize(tokens[t].text, options.language)) {
      for (const auto& phone : word) {
        for (auto symbol : from_espeak(phone.mnemonic, options.language)) {
          expected[t].push_back(symbol);
          stresses[t].push_back(phone.stress);
        }
      }
    }
  }
  auto track = builder.finish(options.language, tokens, expected, stresses);
  track.audio = to_internal_rate(output.samples, output.sample_rate);
  return track;
}

std::string lower_letters(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (std::isalnum(static_cast<unsigned char>(c)))
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

SpeechTrack synthesize_flite(std::string_view text, const TtsOptions& options,
                             const std::vector<text::Token>& tokens) {
  if (!options.language.starts_with("en"))
    fail("the flite engine speaks English only, not '{}'", options.language);
  auto output = detail::flite_synthesize(text, options.voice);
  if (output.samples.empty()) fail("flite produced no audio for the text");
  const double duration = static_cast<double>(output.samples.size()) / output.sample_rate;

  // flite's tokens are the input's words in order; match them to ours by their letters so a
  // token flite drops or splits differently does not shift the rest.
  std::vector<int> token_of_flite(output.tokens.size(), -1);
  std::size_t next = 0;
  for (std::size_t f = 0; f < output.tokens.size(); ++f) {
    auto name = lower_letters(output.tokens[f].name);
    for (std::size_t t = next; t < tokens.size() && t < next + 4; ++t) {
      if (lower_letters(tokens[t].text) == name) {
        token_of_flite[f] = static_cast<int>(t);
        next = t + 1;
        break;
      }
    }
    if (token_of_flite[f] < 0 && next < tokens.size()) token_of_flite[f] = static_cast<int>(next++);
  }
  detail::TrackBuilder builder(duration);
  double start = 0.0;
  for (const auto& segment : output.segments) {
    double end = std::min(static_cast<double>(segment.end), duration);
    bool pause = segment.phone == "pau";
    auto symbol = ascii_upper(segment.phone);
    if (symbol == "AX") symbol = "AH";
    int token = pause || segment.token < 0 ? -1 : token_of_flite[segment.token];
    builder.push(pause ? std::vector<std::string_view>{} : std::vector<std::string_view>{symbol},
                 start, token, segment.stress);
    start = end;
  }
  auto track = builder.finish("en-us", tokens, {}, {});
  track.audio = to_internal_rate(output.samples, output.sample_rate);
  return track;
}

}  // namespace

SpeechTrack synthesize(std::string_view text, const TtsOptions& options) {
  text::check_text(text, "text", kMaxTextBytes);
  if (options.rate_wpm < 80 || options.rate_wpm > 450)
    fail("rate {} words per minute is out of range [80, 450]", options.rate_wpm);
  if (options.pitch < 0 || options.pitch > 100)
    fail("pitch {} is out of range [0, 100]", options.pitch);
  auto tokens = text::words_of(text);
  auto track = options.engine == TtsEngine::flite ? synthesize_flite(text, options, tokens)
                                                  : synthesize_espeak(text, options, tokens);
  check_track(track);
  return track;
}

std::vector<std::string> tts_languages() { return detail::espeak_languages(); }
std::vector<std::string> espeak_voice_variants() { return detail::espeak_variants(); }

}  // namespace orate::speech
