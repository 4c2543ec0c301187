// Per-frame audio features at the animation frame rate.
//
//   orate::audio::FeatureOptions options;            // 30 fps, 40 log-mel, 13 MFCC
//   auto features = orate::audio::extract_features(speech, options);
//   auto mel = features.log_mel_frame(i);             // span of n_mels floats
//   float f0 = features.f0[i];                        // Hz, 0 where unvoiced
//
// Frame i is centred at start_time + i / fps. Features of a chunk of a longer stream can be
// computed alone (set start_time to the chunk's offset): nothing depends on audio outside the chunk
// beyond the analysis window.
#pragma once

#include <span>
#include <vector>

#include "orate/audio/audio.hpp"

namespace orate::audio {

struct FeatureOptions {
  double fps = 30.0;              // output frames per second; (0, 1000]
  int n_mels = 40;                // log-mel filterbank bands; [8, 128]
  int n_mfcc = 13;                // cepstral coefficients (c0 included); [1, n_mels]
  double window_seconds = 0.025;  // spectral analysis window; [0.005, 0.1]
  double mel_fmin = 20.0;         // Hz
  double mel_fmax = 7600.0;       // Hz, at most the Nyquist frequency
  double f0_min = 60.0;           // Hz, lowest pitch searched by YIN
  double f0_max = 500.0;          // Hz, highest pitch searched by YIN
  double yin_threshold = 0.15;    // YIN aperiodicity threshold; (0, 1)
  Seconds start_time = 0.0;       // time of the first sample (for chunks of a stream)
};

struct Accent {
  Seconds time = 0.0;     // syllable nucleus / pitch peak
  float strength = 0.0f;  // [0, 1], relative to the strongest in the input
};

// Mean and standard deviation per dimension, for normalising a learned model's inputs. Stored
// beside the data so a model can be trained on one set and applied with its own statistics.
struct NormalizationStats {
  std::vector<float> mean;
  std::vector<float> stddev;
};

struct Features {
  double fps = 30.0;
  Seconds start_time = 0.0;
  int frame_count = 0;
  int n_mels = 0;
  int n_mfcc = 0;

  std::vector<float> log_mel;         // frame-major: frame_count x n_mels, natural log of power
  std::vector<float> mfcc;            // frame-major: frame_count x n_mfcc
  std::vector<float> rms;             // linear RMS of the window, per frame
  std::vector<float> f0;              // Hz, 0 where unvoiced
  std::vector<float> voicing;         // [0, 1]: 1 - YIN aperiodicity, 0 where silent
  std::vector<float> onset_strength;  // spectral flux of the log-mel spectrum, >= 0
  std::vector<Seconds> onsets;        // peak-picked onset times
  std::vector<Accent> accents;        // prosodic accents

  NormalizationStats log_mel_stats;  // over this input's frames
  NormalizationStats mfcc_stats;

  Seconds frame_time(int frame) const { return start_time + frame / fps; }
  std::span<const float> log_mel_frame(int frame) const {
    return {log_mel.data() + static_cast<std::size_t>(frame) * n_mels,
            static_cast<std::size_t>(n_mels)};
  }
  std::span<const float> mfcc_frame(int frame) const {
    return {mfcc.data() + static_cast<std::size_t>(frame) * n_mfcc,
            static_cast<std::size_t>(n_mfcc)};
  }
};

// Throws orate::Error for options out of range. An empty buffer gives zero frames.
Features extract_features(const AudioBuffer& audio, const FeatureOptions& options = {});

}  // namespace orate::audio
