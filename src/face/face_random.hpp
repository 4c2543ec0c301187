// Seeded randomness for the face layers: a splitmix64 stream, so the same seed gives the same
// numbers on every platform (the standard distributions are implementation-defined).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace orate::face::detail {

class Random {
 public:
  // `salt` separates the streams of different layers drawn from one user seed.
  Random(std::uint64_t seed, std::uint64_t salt) : state_(seed * 0x9E3779B97F4A7C15ull ^ salt) {
    next();
  }

  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // [0, 1)
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double low, double high) { return low + (high - low) * uniform(); }
  bool chance(double probability) { return uniform() < probability; }
  // Standard normal (Box-Muller).
  double normal() {
    double u = 1.0 - uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * std::numbers::pi * uniform());
  }
  // Exponential with the given mean.
  double exponential(double mean) { return -mean * std::log(1.0 - uniform()); }
  std::size_t index(std::size_t count) {
    return static_cast<std::size_t>(uniform() * static_cast<double>(count));
  }

 private:
  std::uint64_t state_;
};

// 0 at x <= 0, 1 at x >= 1, smooth (zero slope) at both ends.
inline double smoothstep(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * (3.0 - 2.0 * x);
}

}  // namespace orate::face::detail
