#include <algorithm>
#include <cmath>

#include "orate/body/build.hpp"
#include "orate/core/error.hpp"
#include "orate/core/numeric.hpp"

namespace orate::body {
namespace {

int frames_for(double seconds, double frame_rate) {
  return std::max(0, static_cast<int>(std::lround(seconds * frame_rate)));
}

}  // namespace

std::vector<int> cut_at_strength_minima(std::span<const double> strength, double frame_rate,
                                        const SegmentationOptions& options) {
  if (!(frame_rate > 0.0)) fail("motion-db: frame rate {} is not positive", frame_rate);
  if (!(options.min_node_seconds >= 0.1) || !(options.max_node_seconds >= options.min_node_seconds) ||
      !(options.max_node_seconds <= 30.0))
    fail("motion-db: node lengths {} s to {} s are outside 0.1 <= min <= max <= 30",
         options.min_node_seconds, options.max_node_seconds);
  if (!(options.minimum_half_window_seconds >= 0.0 && options.minimum_half_window_seconds <= 1.0) ||
      !(options.smoothing_seconds >= 0.0 && options.smoothing_seconds <= 1.0))
    fail("motion-db: minimum window {} s and smoothing {} s must lie in [0, 1]",
         options.minimum_half_window_seconds, options.smoothing_seconds);

  const int n = static_cast<int>(strength.size());
  const int min_frames = std::max(1, frames_for(options.min_node_seconds, frame_rate));
  const int max_frames = std::max(min_frames, frames_for(options.max_node_seconds, frame_rate));
  const int half_window = frames_for(options.minimum_half_window_seconds, frame_rate);
  const std::vector<double> smooth =
      orate::moving_average<double>(strength, frames_for(options.smoothing_seconds, frame_rate) / 2);
  auto s = [&](int i) { return smooth[static_cast<std::size_t>(i)]; };
  auto is_local_minimum = [&](int i) {
    for (int k = std::max(0, i - half_window); k <= std::min(n - 1, i + half_window); ++k)
      if (s(k) < s(i)) return false;
    return true;
  };

  // Cut at the first local minimum that leaves both pieces at least min long; a piece that would
  // grow past max is cut at its weakest frame within the allowed lengths instead.
  std::vector<int> cuts = {0};
  int start = 0;
  while (n - start >= 2 * min_frames) {
    const int lo = start + min_frames;
    const int hi = std::min(start + max_frames, n - min_frames);
    int cut = -1;
    for (int i = lo; i <= hi && cut < 0; ++i)
      if (is_local_minimum(i)) cut = i;
    if (cut < 0) {
      if (n - start <= max_frames) break;
      cut = lo;
      for (int i = lo; i <= hi; ++i)
        if (s(i) < s(cut)) cut = i;
    }
    cuts.push_back(cut);
    start = cut;
  }
  if (n > 0) cuts.push_back(n);
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  // A short last piece joins the previous one (the stretch itself may be shorter than min).
  if (cuts.size() > 2 && cuts[cuts.size() - 1] - cuts[cuts.size() - 2] < min_frames)
    cuts.erase(cuts.end() - 2);
  return cuts;
}

}  // namespace orate::body
