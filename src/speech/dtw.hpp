// Private to speech/: dynamic time warping between two feature sequences.
#pragma once

#include <vector>

namespace orate::speech::detail {

// Row-major frames x dim matrix.
struct FeatureMatrix {
  std::vector<float> values;
  int frames = 0;
  int dim = 0;
  const float* row(int i) const { return values.data() + static_cast<std::size_t>(i) * dim; }
};

struct WarpPath {
  // For each frame of the reference, the (fractional) frame of the query it maps to: the mean
  // of the query frames the path pairs with it.
  std::vector<double> query_of_reference;
  double mean_cost = 0.0;  // mean frame distance along the path
};

// Warps `reference` onto `query` with steps (1,0), (0,1), (1,1) inside a band around the
// diagonal of `band_radius` frames (widened to reach the corner when the lengths differ).
// Throws orate::Error when either input is empty.
WarpPath dtw(const FeatureMatrix& reference, const FeatureMatrix& query, int band_radius);

// How well the path explains the query: for reference frames spread over the input (at most
// `samples`), the fraction of all query frames that lie closer to the reference frame than the
// frame the path pairs it with, averaged. Near 0 when the two say the same thing; about 0.25 or
// more when they do not (a warp always finds some path, but not one through close frames).
// Unlike a raw path cost it does not grow with the difference between the two voices.
double mean_partner_rank(const FeatureMatrix& reference, const FeatureMatrix& query,
                         const WarpPath& path, int samples);

}  // namespace orate::speech::detail
