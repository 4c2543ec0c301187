// Random weights and inputs for the learned face models' tests (test_lip_model.cpp,
// test_upper_face_model.cpp): values scaled like an initialised network's.
#pragma once

#include <cstddef>
#include <random>
#include <vector>

#include "orate/face/tensor.hpp"

namespace orate::test {

// `shapes` (names and shapes, no data) filled with N(0, 0.3) values, in order.
inline std::vector<face::Tensor> random_tensors(std::vector<face::Tensor> shapes,
                                                std::mt19937_64& rng) {
  std::normal_distribution<float> normal(0.0f, 0.3f);
  for (auto& t : shapes) {
    std::size_t n = 1;
    for (int d : t.shape) n *= static_cast<std::size_t>(d);
    for (std::size_t i = 0; i < n; ++i) t.data.push_back(normal(rng));
  }
  return shapes;
}

// `count` raw feature values, N(1, 2) (the tests' normalisation statistics are mean 1, sd 2).
inline std::vector<float> random_features(std::size_t count, std::mt19937_64& rng) {
  std::normal_distribution<float> normal(1.0f, 2.0f);
  std::vector<float> out;
  for (std::size_t i = 0; i < count; ++i) out.push_back(normal(rng));
  return out;
}

}  // namespace orate::test
