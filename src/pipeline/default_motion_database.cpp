// The built-in motion database; see default_motion_database.hpp.
#include "orate/pipeline/default_motion_database.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <random>
#include <utility>
#include <vector>

#include "orate/body/build.hpp"
#include "orate/body/gesture_realiser.hpp"
#include "orate/core/error.hpp"
#include "orate/core/log.hpp"

namespace orate::pipeline {

namespace detail {
std::string embedded_gesture_library();  // embedded_gesture_library.cpp, generated from assets/
}  // namespace detail

namespace {

namespace fs = std::filesystem;

// The graph's edge threshold (leg lengths, RMS over the transition window): a join of a few
// centimetres. Not a percentile of the costs: the gestures' joins at rest cost almost nothing, so
// the 10th percentile (0.004) would call every other join rough and the search would keep to
// long takes, off the speech's rhythm (docs/benchmarks.md, "Built-in gestures").
constexpr double kEdgeSigma = 0.03;
// FNV-1a: a cache key that changes with the library. ORATE_GESTURE_DATABASE_HASH (CMake's
// fingerprint of the realiser's and the build's sources) changes with the code that makes the
// database; kCacheVersion is for a change that fingerprint does not see.
constexpr int kCacheVersion = 5;
std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t hash = 1469598103934665603ull;
  for (unsigned char c : bytes) hash = (hash ^ c) * 1099511628211ull;
  return hash;
}

}  // namespace

std::optional<fs::path> cache_directory() {
  if (const char* dir = std::getenv("ORATE_CACHE_DIR"); dir && *dir) return fs::path(dir);
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return fs::path(xdg) / "orate";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".cache/orate";
  return std::nullopt;
}

body::GestureLibrary builtin_gesture_library() {
  return body::parse_gesture_library(detail::embedded_gesture_library(), "the built-in gestures");
}

body::MotionDatabase build_gesture_database(std::string_view library_json, std::string_view source) {
  const body::GestureLibrary library = body::parse_gesture_library(library_json, source);
  std::random_device entropy;
  const fs::path dir = fs::temp_directory_path() /
                       fmt::format("orate-gestures-{}-{:08x}", getpid(), entropy());
  struct Remove {
    fs::path dir;
    ~Remove() {
      std::error_code ignored;
      fs::remove_all(dir, ignored);
    }
  } remove{dir};
  body::write_gesture_takes(library, dir);
  body::BuildOptions build;
  build.graph.connect_components = true;
  build.graph.sigma = kEdgeSigma;
  return body::build_motion_database(dir, build);
}

void prune_cache(const fs::path& kept, std::string_view prefix, std::string_view extension) {
  std::error_code error;
  std::vector<std::pair<fs::file_time_type, fs::path>> others;
  for (const fs::directory_entry& entry : fs::directory_iterator(kept.parent_path(), error)) {
    const std::string name = entry.path().filename().string();
    if (entry.path() == kept || !name.starts_with(prefix) || !name.ends_with(extension) ||
        !entry.is_regular_file(error))
      continue;
    others.emplace_back(entry.last_write_time(error), entry.path());
  }
  if (others.size() < kKeptCacheFiles) return;
  std::sort(others.begin(), others.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t i = kKeptCacheFiles - 1; i < others.size(); ++i) {
    fs::remove(others[i].second, error);
    if (!error) log::info("cache: removed {}, made by another build", others[i].second.string());
  }
}

const body::MotionDatabase& default_motion_database() {
  static std::once_flag once;
  static std::optional<body::MotionDatabase> db;
  std::call_once(once, [] {
    const std::string library = detail::embedded_gesture_library();
    const auto dir = cache_directory();
    const fs::path cached = dir ? *dir / fmt::format("gestures-{:016x}-{}-{}.omdb", fnv1a(library),
                                                     kCacheVersion, ORATE_GESTURE_DATABASE_HASH)
                                : fs::path();
    std::error_code error;
    if (dir && fs::is_regular_file(cached, error)) {
      try {
        db.emplace(body::load_motion_database(cached));
        return;
      } catch (const Error& e) {
        log::info("default motion database: rebuilding the cached one ({})", e.what());
      }
    }
    db.emplace(build_gesture_database(library, "the built-in gesture library"));
    if (!dir) return;
    fs::create_directories(*dir, error);
    try {
      body::save_motion_database(cached, *db);
      prune_cache(cached, "gestures-", ".omdb");
    } catch (const Error& e) {
      log::info("default motion database: not cached ({})", e.what());
    }
  });
  return *db;
}

}  // namespace orate::pipeline
