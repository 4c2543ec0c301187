// The built-in motion database: the built-in gesture library (assets/gestures/library.json,
// compiled in) realised on the default skeleton and built like a mocap database
// (docs/gestures.md). orate animate, render and say use it when no --motion-db is given.
//
//   const orate::body::MotionDatabase& db = orate::pipeline::default_motion_database();
//   request.motion_database = &db;
//
// Made once per process: loaded from the cache (ORATE_CACHE_DIR, else $XDG_CACHE_HOME/orate,
// else ~/.cache/orate; file gestures-HASH-VERSION-CODE.omdb: the hash of the library, the format
// version and a fingerprint of the code that makes it),
// or built (about 1.5 s on 2 cores) and saved there; a cache that cannot be written is skipped.
#pragma once

#include <filesystem>
#include <optional>
#include <string_view>

#include "orate/body/gesture_library.hpp"
#include "orate/body/motion_database.hpp"

namespace orate::pipeline {

const body::MotionDatabase& default_motion_database();

// The built-in gesture library itself (what the default database is realised from).
body::GestureLibrary builtin_gesture_library();

// Builds it afresh from a library's JSON text (what default_motion_database does on a cache
// miss), via takes written to a temporary folder that is removed again.
body::MotionDatabase build_gesture_database(std::string_view library_json, std::string_view source);

// The folder orate caches built defaults in; nullopt when no home or cache folder is known.
std::optional<std::filesystem::path> cache_directory();

// Cached defaults of other builds (other fingerprints) pile up as orate changes: once `kept` is
// written, of the files beside it whose names start with `prefix` and end with `extension`, all
// but the kKeptCacheFiles newest (by write time; `kept` always stays) are removed. Files that
// cannot be removed are left; nothing throws.
inline constexpr std::size_t kKeptCacheFiles = 3;
void prune_cache(const std::filesystem::path& kept, std::string_view prefix,
                 std::string_view extension);

}  // namespace orate::pipeline
