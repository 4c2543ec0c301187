// Pitch relative to the speaker, for the upper-face models (upper_face.cpp reads it for brow
// raises and lowering, upper_face_model.cpp feeds it to the network). Not public.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "orate/audio/features.hpp"

namespace orate::face::detail {

// Pitch in semitones relative to the median of voiced frames; NaN where unvoiced.
inline std::vector<double> semitones(const audio::Features& features) {
  std::vector<double> voiced;
  for (int i = 0; i < features.frame_count; ++i)
    if (features.f0[i] > 0.0f && features.voicing[i] > 0.5f) voiced.push_back(features.f0[i]);
  std::vector<double> out(static_cast<std::size_t>(features.frame_count),
                          std::numeric_limits<double>::quiet_NaN());
  if (voiced.empty()) return out;
  std::nth_element(voiced.begin(), voiced.begin() + voiced.size() / 2, voiced.end());
  const double median = voiced[voiced.size() / 2];
  for (int i = 0; i < features.frame_count; ++i)
    if (features.f0[i] > 0.0f && features.voicing[i] > 0.5f)
      out[i] = 12.0 * std::log2(features.f0[i] / median);
  return out;
}

}  // namespace orate::face::detail
