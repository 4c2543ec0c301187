#include "orate/speech/speech_track.hpp"

#include <cmath>

#include "orate/core/error.hpp"
#include "orate/speech/phonemes.hpp"

namespace orate::speech {

namespace {
// Timings are kept to the sample or the millisecond; the audio may be a resampled copy.
constexpr Seconds kTimeTolerance = 0.002;
}  // namespace

void check_track(const SpeechTrack& track) {
  const Seconds duration = track.audio.duration();
  Seconds cursor = 0.0;
  for (std::size_t i = 0; i < track.phonemes.size(); ++i) {
    const auto& p = track.phonemes[i];
    if (!find_phoneme(p.value.symbol))
      fail("speech track: phoneme {} has unknown symbol '{}'", i, p.value.symbol);
    if (std::abs(p.start - cursor) > kTimeTolerance)
      fail("speech track: phoneme {} starts at {:.3f} s, expected {:.3f} s", i, p.start, cursor);
    if (p.end <= p.start) fail("speech track: phoneme {} has no duration", i);
    if (p.value.word >= static_cast<int>(track.words.size()))
      fail("speech track: phoneme {} refers to word {} of {}", i, p.value.word, track.words.size());
    cursor = p.end;
  }
  if (!track.phonemes.empty() && std::abs(cursor - duration) > kTimeTolerance + 0.001)
    fail("speech track: phonemes end at {:.3f} s, audio at {:.3f} s", cursor, duration);
  for (std::size_t i = 0; i < track.words.size(); ++i) {
    const auto& w = track.words[i];
    if (w.end < w.start) fail("speech track: word {} ends before it starts", i);
    if (i > 0 && w.start < track.words[i - 1].end - kTimeTolerance)
      fail("speech track: word {} overlaps word {}", i, i - 1);
  }
}

}  // namespace orate::speech
