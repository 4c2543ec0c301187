// How close a predicted face track is to a reference one (a capture, or another model's output).
//
//   auto report = orate::face::compare_face_tracks(predicted, truth,
//   orate::face::active_mouth_channels()); for (const auto& c : report.channels) fmt::print("{} r
//   {:.3f} mse {:.4f}\n", name(c.shape), c.pearson_r, c.mse); fmt::print("mean r {:.3f}, lag {:.0f}
//   ms\n", report.mean_r, 1000 * report.lag_seconds);
//
// The prediction is sampled (linearly) at the reference's frame times where both tracks have
// frames. Per channel: Pearson r (0 when either curve is constant) and mean squared error. The lag
// is the shift of the prediction, within ±max_lag_seconds in steps of one reference frame, that
// maximises the cross-correlation summed over the channels: positive when the prediction comes
// late.
#pragma once

#include <vector>

#include "orate/face/face_track.hpp"

namespace orate::face {

// The mouth channels real lip captures animate (the FACEGOOD rig's active ones): jawOpen,
// mouthClose, mouthFunnel, mouthPucker, mouthSmile L/R, mouthStretch L/R, mouthRollLower/Upper,
// mouthLowerDown L/R, mouthUpperUp L/R.
std::vector<BlendShape> active_mouth_channels();

struct ChannelComparison {
  BlendShape shape{};
  double pearson_r = 0.0;
  double mse = 0.0;
};

struct TrackComparison {
  int frames = 0;  // reference frames compared
  std::vector<ChannelComparison> channels;
  double mean_r = 0.0;
  double mean_mse = 0.0;
  double lag_seconds = 0.0;
};

struct ComparisonOptions {
  double max_lag_seconds = 0.5;  // [0, 5]
};

// Throws orate::Error when the tracks do not overlap in time or no channel is given.
TrackComparison compare_face_tracks(const FaceTrack& predicted, const FaceTrack& truth,
                                    const std::vector<BlendShape>& channels,
                                    const ComparisonOptions& options = {});

// Pearson correlation of two equally long series; 0 when either is constant.
double pearson_r(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace orate::face
