// The shared mocap the motion data tests read (../shared/data/mocap); empty when absent.
#pragma once

#include <algorithm>
#include <filesystem>
#include <vector>

#include "test_data.hpp"

namespace orate::motion::test {

inline constexpr const char* kZeggs = "mocap/zeggs/067_Speech_2_x_1_0.bvh";

// Every Bandai Namco take of both datasets, sorted.
inline std::vector<std::filesystem::path> bandai_files() {
  std::vector<std::filesystem::path> files;
  for (const char* set : {"mocap/bandai/dataset-1", "mocap/bandai/dataset-2"}) {
    const auto dir = orate::test::data_file(set);
    if (dir.empty()) continue;
    for (const auto& entry : std::filesystem::directory_iterator(dir))
      if (entry.path().extension() == ".bvh") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace orate::motion::test
