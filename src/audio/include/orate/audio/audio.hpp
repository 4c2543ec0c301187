// Audio in and out. Every stage works on mono float samples at one internal rate.
//
//   auto speech = orate::audio::load_audio("take.flac");   // any rate/channels -> mono 16 kHz
//   orate::audio::write_wav("out.wav", speech);
#pragma once

#include <filesystem>
#include <vector>

#include "orate/core/timeline.hpp"

namespace orate::audio {

// 16 kHz: what the pocketsphinx acoustic model expects and enough for every feature we compute.
inline constexpr int kInternalSampleRate = 16000;

struct AudioBuffer {
  std::vector<float> samples;  // mono, nominally in [-1, 1]
  int sample_rate = kInternalSampleRate;

  Seconds duration() const {
    return sample_rate > 0 ? static_cast<Seconds>(samples.size()) / sample_rate : 0.0;
  }
};

// Longest input accepted (a longer file is refused, not truncated): 2 hours.
inline constexpr Seconds kMaxInputSeconds = 2.0 * 3600.0;

// Decodes WAV, FLAC, OGG/Vorbis, Opus and MP3 (libsndfile), mixes down to mono and resamples to
// `target_rate`. Throws orate::Error naming the file for a missing, empty, truncated or
// undecodable file.
AudioBuffer load_audio(const std::filesystem::path& file, int target_rate = kInternalSampleRate);

// Band-limited resampling (libsamplerate, medium sinc: flat to 6.8 kHz at 16 kHz output, 3x
// faster than best sinc). Same rate returns a copy.
AudioBuffer resample(const AudioBuffer& audio, int target_rate);

// Mono 16-bit PCM WAV, written atomically (a temporary file renamed on success).
void write_wav(const std::filesystem::path& file, const AudioBuffer& audio);

}  // namespace orate::audio
