// Small numeric helpers shared by the stages: a centred moving average and a percentile.
//
//   std::vector<double> smooth = orate::moving_average<double>(curve, 3);   // +-3 samples
//   double p95 = orate::percentile(values, 95.0);
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

namespace orate {

// Centred moving average over +-half samples, the window shortened at the ends (prefix sums in
// double); half <= 0 gives a copy.
template <typename T>
std::vector<T> moving_average(std::span<const T> values, int half) {
  if (half <= 0 || values.empty()) return {values.begin(), values.end()};
  const auto n = static_cast<std::ptrdiff_t>(values.size());
  std::vector<double> prefix(values.size() + 1, 0.0);
  for (std::size_t i = 0; i < values.size(); ++i) prefix[i + 1] = prefix[i] + static_cast<double>(values[i]);
  std::vector<T> out(values.size());
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const std::ptrdiff_t lo = std::max<std::ptrdiff_t>(0, i - half);
    const std::ptrdiff_t hi = std::min<std::ptrdiff_t>(n - 1, i + half);
    out[static_cast<std::size_t>(i)] = static_cast<T>(
        (prefix[static_cast<std::size_t>(hi + 1)] - prefix[static_cast<std::size_t>(lo)]) /
        static_cast<double>(hi - lo + 1));
  }
  return out;
}

// The p-th percentile (p in [0, 100]) with linear interpolation between order statistics (rank
// p / 100 * (n - 1), numpy's default); 0 for no values.
inline double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double rank = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(rank));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  const double t = rank - static_cast<double>(below);
  return values[below] + t * (values[above] - values[below]);
}

}  // namespace orate
