// Measures of lip sync against a phoneme timeline.
//
//   auto report = orate::face::bilabial_closure(face, speech, {});
//   fmt::print("{}/{} closed ({:.1f}%)\n", report.closed, report.total, 100 * report.rate());
//
// A bilabial (viseme class bilabial: P B M) counts as closed when, at its midpoint (the face
// sampled linearly between frames), all of:
//   mouthClose >= min_mouth_close          the lips actively close (not just a jaw at rest)
//   jawOpen - mouthClose <= max_lip_gap     ARKit's lips meet when mouthClose equals jawOpen
//   each of mouthLowerDown L/R, mouthUpperUp L/R <= max_lip_part   nothing pulls them apart
//   mouthFunnel <= max_funnel               no open tube between them
#pragma once

#include <string>
#include <vector>

#include "orate/face/face_track.hpp"
#include "orate/speech/speech_track.hpp"

namespace orate::face {

struct ClosureCriteria {
  double min_mouth_close = 0.05;  // [0, 1]
  double max_lip_gap = 0.02;      // [0, 1]
  double max_lip_part = 0.10;     // [0, 1]
  double max_funnel = 0.10;       // [0, 1]
};

// Whether the lips are closed at time t by the criteria above.
bool lips_closed(const FaceTrack& face, Seconds t, const ClosureCriteria& criteria = {});

struct ClosureMiss {
  std::string symbol;
  Seconds time = 0.0;  // the phoneme's midpoint
  float jaw_open = 0.0f, mouth_close = 0.0f;
};

struct ClosureReport {
  int total = 0;   // bilabial phonemes whose midpoint lies inside the face track
  int closed = 0;
  std::vector<ClosureMiss> misses;
  double rate() const { return total > 0 ? static_cast<double>(closed) / total : 1.0; }
};

ClosureReport bilabial_closure(const FaceTrack& face, const speech::SpeechTrack& speech,
                               const ClosureCriteria& criteria = {});

}  // namespace orate::face
