// Text-to-speech with phoneme and word timing.
//
//   orate::speech::TtsOptions options;
//   options.language = "cmn";
//   auto track = orate::speech::synthesize("你好，我有三个想法。", options);
//
// Engines: espeak-ng (every language it has) and flite (English only). The returned audio is at
// the internal rate (16 kHz); timings are those the engine reports, exact to the sample.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "orate/speech/speech_track.hpp"

namespace orate::speech {

enum class TtsEngine { espeak, flite };

struct TtsOptions {
  TtsEngine engine = TtsEngine::espeak;
  std::string language = "en-us";  // espeak language code ("en-us", "cmn", "de", ...); flite: en
  std::string voice;               // espeak variant ("f3", "m1", ...) or flite voice ("slt",
                                   // "kal"); empty = the language's default
  int rate_wpm = 175;              // words per minute; [80, 450] (espeak only)
  int pitch = 50;                  // base pitch; [0, 100] (espeak only)
};

// Longest text accepted in one call (bytes). Longer text is refused with a message; split it.
inline constexpr std::size_t kMaxTextBytes = 64 * 1024;

// Throws orate::Error for empty or unspeakable text, invalid UTF-8, unknown language or voice.
SpeechTrack synthesize(std::string_view text, const TtsOptions& options = {});

// espeak language codes that synthesize() accepts.
std::vector<std::string> tts_languages();
// espeak voice variants accepted as TtsOptions::voice ("f3", "m1", "klatt", ...).
std::vector<std::string> espeak_voice_variants();

}  // namespace orate::speech
