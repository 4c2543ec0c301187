#include "orate/face/track_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "orate/core/error.hpp"

namespace orate::face {

std::vector<BlendShape> active_mouth_channels() {
  using B = BlendShape;
  return {B::jawOpen,          B::mouthClose,       B::mouthFunnel,        B::mouthPucker,
          B::mouthSmileLeft,   B::mouthSmileRight,  B::mouthStretchLeft,   B::mouthStretchRight,
          B::mouthRollLower,   B::mouthRollUpper,   B::mouthLowerDownLeft, B::mouthLowerDownRight,
          B::mouthUpperUpLeft, B::mouthUpperUpRight};
}

double pearson_r(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  if (n < 2) return 0.0;
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < n; ++i) ma += a[i], mb += b[i];
  ma /= static_cast<double>(n);
  mb /= static_cast<double>(n);
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  constexpr double kConstant = 1e-12;
  if (saa < kConstant || sbb < kConstant) return 0.0;
  return sab / std::sqrt(saa * sbb);
}

TrackComparison compare_face_tracks(const FaceTrack& predicted, const FaceTrack& truth,
                                    const std::vector<BlendShape>& channels,
                                    const ComparisonOptions& options) {
  if (channels.empty()) fail("compare face tracks: no channels to compare");
  if (!(options.max_lag_seconds >= 0.0 && options.max_lag_seconds <= 5.0))
    fail("compare face tracks: max_lag_seconds {} out of [0, 5]", options.max_lag_seconds);
  const Seconds begin = std::max(predicted.start_time, truth.start_time);
  const Seconds end =
      std::min(predicted.start_time + predicted.duration(), truth.start_time + truth.duration());
  std::vector<int> frames;
  for (int i = 0; i < truth.frame_count; ++i)
    if (truth.frame_time(i) >= begin - 1e-9 && truth.frame_time(i) <= end + 1e-9)
      frames.push_back(i);
  if (frames.size() < 2)
    fail(
        "compare face tracks: the prediction ({:.2f}-{:.2f} s) and the reference ({:.2f}-{:.2f} s) "
        "do not overlap",
        predicted.start_time, predicted.start_time + predicted.duration(), truth.start_time,
        truth.start_time + truth.duration());
  TrackComparison report;
  report.frames = static_cast<int>(frames.size());
  std::vector<std::vector<double>> pred(channels.size()), ref(channels.size());
  for (std::size_t c = 0; c < channels.size(); ++c) {
    for (int i : frames) {
      pred[c].push_back(predicted.sample(channels[c], truth.frame_time(i)));
      ref[c].push_back(truth.at(i, channels[c]));
    }
    ChannelComparison out{channels[c], pearson_r(pred[c], ref[c]), 0.0};
    for (std::size_t i = 0; i < frames.size(); ++i) out.mse += std::pow(pred[c][i] - ref[c][i], 2);
    out.mse /= static_cast<double>(frames.size());
    report.mean_r += out.pearson_r;
    report.mean_mse += out.mse;
    report.channels.push_back(out);
  }
  report.mean_r /= static_cast<double>(channels.size());
  report.mean_mse /= static_cast<double>(channels.size());
  // Lag: the prediction shifted by s frames is compared with the reference: pred[i + s] ~ ref[i].
  const int max_shift = static_cast<int>(std::floor(options.max_lag_seconds * truth.fps + 1e-9));
  const int n = static_cast<int>(frames.size());
  double best = -std::numeric_limits<double>::infinity();
  for (int shift = -max_shift; shift <= max_shift; ++shift) {
    if (n - std::abs(shift) < 2) continue;
    double score = 0.0;
    for (std::size_t c = 0; c < channels.size(); ++c) {
      std::vector<double> a, b;
      for (int i = std::max(0, -shift); i < std::min(n, n - shift); ++i) {
        a.push_back(pred[c][static_cast<std::size_t>(i + shift)]);
        b.push_back(ref[c][static_cast<std::size_t>(i)]);
      }
      score += pearson_r(a, b);
    }
    if (score > best + 1e-12 ||
        (std::abs(score - best) <= 1e-12 &&
         std::abs(shift) <
             std::abs(static_cast<int>(std::lround(report.lag_seconds * truth.fps))))) {
      best = score;
      report.lag_seconds = shift / truth.fps;
    }
  }
  return report;
}

}  // namespace orate::face
