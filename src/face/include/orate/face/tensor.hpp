// A named float32 tensor, as the learned models' weights files store them (lip_model.hpp,
// upper_face_model.hpp): row-major values, a linear layer's weight [out, in] as PyTorch stores it.
#pragma once

#include <string>
#include <vector>

namespace orate::face {

struct Tensor {
  std::string name;
  std::vector<int> shape;
  std::vector<float> data;  // row-major; a linear layer's weight is [out, in] as in PyTorch
};

}  // namespace orate::face
