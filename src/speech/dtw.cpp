#include "dtw.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "orate/core/error.hpp"

namespace orate::speech::detail {

namespace {

float distance(const float* a, const float* b, int dim) {
  float sum = 0.0f;
  for (int k = 0; k < dim; ++k) {
    float d = a[k] - b[k];
    sum += d * d;
  }
  return std::sqrt(sum / static_cast<float>(dim));
}

enum Step : std::uint8_t { kDiagonal = 0, kReference = 1, kQuery = 2 };

}  // namespace

WarpPath dtw(const FeatureMatrix& reference, const FeatureMatrix& query, int band_radius) {
  const int n = reference.frames;
  const int m = query.frames;
  if (n == 0 || m == 0) fail("cannot time-warp an empty feature sequence");
  const int dim = reference.dim;
  const double slope = static_cast<double>(m) / n;
  const int radius = std::max(band_radius, 2);
  // Row i of the band covers query frames [lo(i), hi(i)).
  auto lo = [&](int i) { return std::max(0, static_cast<int>(std::floor(i * slope)) - radius); };
  auto hi = [&](int i) {
    return std::min(m, static_cast<int>(std::ceil((i + 1) * slope)) + radius);
  };
  const int width = std::min(m, static_cast<int>(std::ceil(slope)) + 2 * radius + 2);
  constexpr float kInf = std::numeric_limits<float>::infinity();

  std::vector<std::uint8_t> steps(static_cast<std::size_t>(n) * width, kDiagonal);
  std::vector<float> previous(width, kInf), current(width, kInf);
  std::vector<int> length_previous(width, 0), length_current(width, 0);
  int previous_lo = 0, previous_hi = 0;
  for (int i = 0; i < n; ++i) {
    const int row_lo = lo(i), row_hi = hi(i);
    std::fill(current.begin(), current.end(), kInf);
    for (int j = row_lo; j < row_hi; ++j) {
      const int c = j - row_lo;
      const float d = distance(reference.row(i), query.row(j), dim);
      float best = kInf;
      int best_length = 0;
      std::uint8_t step = kDiagonal;
      if (i == 0 && j == 0) {
        best = 0.0f;
      } else {
        auto take = [&](float cost, int length, std::uint8_t s) {
          if (cost < best) best = cost, best_length = length, step = s;
        };
        if (i > 0 && j - 1 >= previous_lo && j - 1 < previous_hi)
          take(previous[j - 1 - previous_lo], length_previous[j - 1 - previous_lo], kDiagonal);
        if (i > 0 && j >= previous_lo && j < previous_hi)
          take(previous[j - previous_lo], length_previous[j - previous_lo], kReference);
        if (j > row_lo) take(current[c - 1], length_current[c - 1], kQuery);
      }
      current[c] = best + d;
      length_current[c] = best_length + 1;
      steps[static_cast<std::size_t>(i) * width + c] = step;
    }
    std::swap(previous, current);
    std::swap(length_previous, length_current);
    previous_lo = row_lo;
    previous_hi = row_hi;
  }
  const int last = m - 1 - previous_lo;
  if (last < 0 || last >= previous_hi - previous_lo || !std::isfinite(previous[last]))
    fail("time warping found no path between the two sequences");

  WarpPath path;
  path.mean_cost = previous[last] / static_cast<double>(length_previous[last]);
  std::vector<double> sum(n, 0.0);
  std::vector<int> count(n, 0);
  for (int i = n - 1, j = m - 1;;) {
    sum[i] += j;
    ++count[i];
    if (i == 0 && j == 0) break;
    auto step = steps[static_cast<std::size_t>(i) * width + (j - lo(i))];
    if (step == kDiagonal) {
      --i, --j;
    } else if (step == kReference) {
      --i;
    } else {
      --j;
    }
  }
  path.query_of_reference.resize(n);
  for (int i = 0; i < n; ++i) path.query_of_reference[i] = sum[i] / std::max(count[i], 1);

  return path;
}

double mean_partner_rank(const FeatureMatrix& reference, const FeatureMatrix& query,
                         const WarpPath& path, int samples) {
  const int n = reference.frames, m = query.frames, dim = reference.dim;
  if (n == 0 || m == 0 || samples <= 0) return 1.0;
  const int count = std::min(n, samples);
  double total = 0.0;
  for (int s = 0; s < count; ++s) {
    int i = static_cast<int>((static_cast<long long>(s) * n) / count);
    int j = std::clamp(static_cast<int>(std::lround(path.query_of_reference[i])), 0, m - 1);
    const float partner = distance(reference.row(i), query.row(j), dim);
    int closer = 0;
    for (int k = 0; k < m; ++k) closer += distance(reference.row(i), query.row(k), dim) < partner;
    total += static_cast<double>(closer) / m;
  }
  return total / count;
}

}  // namespace orate::speech::detail
