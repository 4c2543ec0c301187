#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "orate/body/build.hpp"
#include "orate/core/error.hpp"

namespace orate::body {
namespace {

constexpr double kFps = 30.0;
constexpr int kFrameSlack = 1;  // a cut may land one frame off a sampled minimum

std::vector<double> beats(int frames, double period_seconds) {
  std::vector<double> s;
  for (int f = 0; f < frames; ++f) {
    const double x = std::sin(std::numbers::pi * f / kFps / period_seconds);
    s.push_back(x * x);  // minima at multiples of period_seconds
  }
  return s;
}

TEST(Segmentation, CutsAtLocalMinima) {
  const auto strength = beats(300, 1.0);  // 10 s, minima every second
  const auto cuts = cut_at_strength_minima(strength, kFps, SegmentationOptions{});
  ASSERT_GE(cuts.size(), 3u);
  EXPECT_EQ(cuts.front(), 0);
  EXPECT_EQ(cuts.back(), 300);
  for (std::size_t k = 1; k + 1 < cuts.size(); ++k) {
    const int to_minimum = cuts[k] % 30;
    EXPECT_LE(std::min(to_minimum, 30 - to_minimum), kFrameSlack) << "cut at frame " << cuts[k];
  }
}

TEST(Segmentation, RespectsMinimumAndMaximumLengths) {
  SegmentationOptions options;
  options.min_node_seconds = 0.8;
  options.max_node_seconds = 2.0;
  for (double period : {0.2, 0.5, 1.0, 5.0}) {  // minima too close, fine, and too far apart
    const auto cuts = cut_at_strength_minima(beats(600, period), kFps, options);
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      const int length = cuts[k + 1] - cuts[k];
      EXPECT_GE(length, 24) << "period " << period;
      EXPECT_LE(length, 60) << "period " << period;
    }
  }
}

TEST(Segmentation, ShortStretchIsOneNode) {
  const auto cuts = cut_at_strength_minima(beats(10, 1.0), kFps, SegmentationOptions{});
  EXPECT_EQ(cuts, (std::vector<int>{0, 10}));
}

TEST(Segmentation, RefusesLengthsOutsideTheirRange) {
  SegmentationOptions options;
  options.min_node_seconds = 3.0;
  options.max_node_seconds = 2.0;
  EXPECT_THROW(cut_at_strength_minima(beats(100, 1.0), kFps, options), Error);
  options.min_node_seconds = 0.01;
  EXPECT_THROW(cut_at_strength_minima(beats(100, 1.0), kFps, options), Error);
}

}  // namespace
}  // namespace orate::body
