// Hand-made speech tracks with known phoneme timings, for the lip model tests.
#pragma once

#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "orate/speech/phonemes.hpp"
#include "orate/speech/speech_track.hpp"

namespace orate::face::test_tracks {

struct Phone {
  std::string symbol;
  double seconds;
  float amplitude = -1.0f;  // of the audio under it; -1: by class (vowels loud, pauses silent)
};

// Phonemes back to back from 0, and audio under them: a 150 Hz buzz with harmonics, loud on
// vowels, quieter on consonants, silent in pauses, so loudness features behave like speech.
inline speech::SpeechTrack make_track(const std::vector<Phone>& phones,
                                      std::string language = "en-us") {
  speech::SpeechTrack track;
  track.language = std::move(language);
  const int rate = track.audio.sample_rate;
  double cursor = 0.0;
  for (const auto& phone : phones) {
    const auto* info = speech::find_phoneme(phone.symbol);
    bool vowel = info && info->phoneme_class == speech::PhonemeClass::vowel;
    speech::Phoneme p{phone.symbol, vowel ? 1 : -1, -1};
    track.phonemes.push_back({p, cursor, cursor + phone.seconds});
    float amplitude = phone.amplitude >= 0.0f ? phone.amplitude
                      : phone.symbol == speech::kSilence ? 0.0f
                      : vowel                            ? 0.3f
                                                         : 0.05f;
    auto begin = static_cast<long>(std::lround(cursor * rate));
    cursor += phone.seconds;
    auto end = static_cast<long>(std::lround(cursor * rate));
    for (long n = begin; n < end; ++n) {
      double t = static_cast<double>(n) / rate;
      double buzz = 0.0;
      for (int h = 1; h <= 8; ++h) buzz += std::sin(2.0 * std::numbers::pi * 150.0 * h * t) / h;
      track.audio.samples.push_back(static_cast<float>(amplitude * 0.5 * buzz));
    }
  }
  return track;
}

inline double midpoint(const speech::SpeechTrack& track, std::size_t phoneme) {
  const auto& p = track.phonemes.at(phoneme);
  return 0.5 * (p.start + p.end);
}

}  // namespace orate::face::test_tracks
