#include "orate/face/lip_metrics.hpp"

#include <algorithm>

#include "orate/speech/phonemes.hpp"

namespace orate::face {

bool lips_closed(const FaceTrack& face, Seconds t, const ClosureCriteria& criteria) {
  using enum BlendShape;
  auto at = [&](BlendShape shape) { return static_cast<double>(face.sample(shape, t)); };
  double close = at(mouthClose), jaw = at(jawOpen);
  double part = std::max({at(mouthLowerDownLeft), at(mouthLowerDownRight), at(mouthUpperUpLeft),
                          at(mouthUpperUpRight)});
  return close >= criteria.min_mouth_close && jaw - close <= criteria.max_lip_gap &&
         part <= criteria.max_lip_part && at(mouthFunnel) <= criteria.max_funnel;
}

ClosureReport bilabial_closure(const FaceTrack& face, const speech::SpeechTrack& speech,
                               const ClosureCriteria& criteria) {
  ClosureReport report;
  if (face.frame_count == 0) return report;
  Seconds first = face.frame_time(0), last = face.frame_time(face.frame_count - 1);
  for (const auto& p : speech.phonemes) {
    if (speech::viseme_of(p.value.symbol) != speech::Viseme::bilabial) continue;
    Seconds mid = 0.5 * (p.start + p.end);
    if (mid < first || mid > last) continue;
    ++report.total;
    if (lips_closed(face, mid, criteria)) {
      ++report.closed;
    } else {
      report.misses.push_back({p.value.symbol, mid, face.sample(BlendShape::jawOpen, mid),
                               face.sample(BlendShape::mouthClose, mid)});
    }
  }
  return report;
}

}  // namespace orate::face
