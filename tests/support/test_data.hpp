// Where tests find the shared public data (../shared/data, set by the ORATE_DATA_DIR CMake option
// or the ORATE_DATA_DIR environment variable, which wins).
//
//   auto wav = orate::test::data_file("speech/tts-alignment-sample/tts.wav");
//   if (wav.empty()) GTEST_SKIP() << "shared data not available";
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include "orate/core/error.hpp"

#include <unistd.h>

namespace orate::test {

inline std::filesystem::path data_dir() {
  if (const char* env = std::getenv("ORATE_DATA_DIR"); env && *env) return env;
  return ORATE_DATA_DIR;
}

// Full path of a file under the data folder, or empty when it does not exist.
inline std::filesystem::path data_file(const std::string& relative) {
  auto path = data_dir() / relative;
  return std::filesystem::exists(path) ? path : std::filesystem::path{};
}

// A fresh temporary folder for a test's outputs, under the build tree. The process id keeps
// test processes that CTest runs in parallel (one per test case) out of each other's folders.
inline std::filesystem::path temp_dir(const std::string& name) {
  auto dir = std::filesystem::path(ORATE_BINARY_DIR) / "test-output" /
             (name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The message of the orate::Error that f throws, or "(no error)".
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace orate::test
