// Private to the face module: the articulatory parameters both lip models blend, their mapping
// onto ARKit channels, and the loudness curve that drives the jaw.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "orate/audio/features.hpp"
#include "orate/face/coarticulation.hpp"

namespace orate::face::detail {

// What a lip-sync model decides per frame; every value in [0, 1].
enum Articulator : int {
  kJaw,      // jaw opening (before the loudness gain)
  kClosure,  // share of the jaw's gap the lips close (1 = lips meet)
  kPress,    // lips pressed together
  kFunnel,   // lips protruded and open (the "oo" of "who" with an open tube)
  kPucker,   // lips protruded and compressed
  kSpread,   // corners drawn back ("ee", "s")
  kTuck,     // lower lip raised under the upper teeth ("f", "v")
  kPart,     // lips parted off the teeth, beyond what the jaw does
  kTongue,   // tongue tip between the teeth ("th")
};
inline constexpr int kArticulatorCount = 9;
using Articulation = std::array<float, kArticulatorCount>;

// The rest pose: jaw shut, lips together, nothing else.
inline constexpr Articulation kRest = {0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};

// Writes the jaw, mouth and tongue channels of one frame (others untouched). `jaw_gain`
// multiplies the jaw opening (loudness); `lip_strength` the lip shapes.
void write_arkit(const Articulation& a, float jaw_gain, float lip_strength, std::span<float> frame);

// RMS in dB per feature frame, lightly smoothed, with the loud reference of the speech in it.
struct Loudness {
  std::vector<float> db;
  double fps = 30.0;
  Seconds start_time = 0.0;
  float reference_db = 0.0f;  // 95th percentile of the frames above the floor
  bool has_speech = false;    // some frame above the floor

  float db_at(Seconds t) const;  // linear between frames, held at the ends
  // 0 at reference - range_db or quieter, 1 at the reference or louder.
  float normalized_at(Seconds t, double range_db) const;
};
// Frames quieter than floor_db (dBFS) do not count towards the reference. With hold_seconds > 0
// each frame takes the loudest within that distance first: the syllable's loudness rather than
// the frame's, so a consonant's dip does not close the jaw the phonemes hold open.
Loudness loudness_of(const audio::Features& features, double floor_db = -60.0,
                     double hold_seconds = 0.0);

float jaw_gain(const JawLoudness& jaw, float normalized_loudness);

// Both models check their common options the same way.
void check_jaw_loudness(const JawLoudness& jaw, const char* who);

// Output frames covering [0, duration] at fps: frame i at i / fps.
int frame_count_for(Seconds duration, double fps);

float smoothstep(float x);  // 0 below 0, 1 above 1, C1 in between

}  // namespace orate::face::detail
