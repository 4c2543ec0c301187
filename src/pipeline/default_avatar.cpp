// The built-in avatar's cached GLB; see default_avatar.hpp.
#include "orate/pipeline/default_avatar.hpp"

#include <fmt/format.h>

#include "orate/avatar/default_avatar.hpp"
#include "orate/core/error.hpp"
#include "orate/core/log.hpp"
#include "orate/pipeline/default_motion_database.hpp"

namespace orate::pipeline {

namespace fs = std::filesystem;

avatar::Avatar load_default_avatar() {
  const fs::path dir = cache_directory().value_or(fs::temp_directory_path() / "orate");
  const fs::path file = dir / fmt::format("default-avatar-{}.glb", avatar::default_avatar_fingerprint());
  std::error_code error;
  if (fs::is_regular_file(file, error)) {
    try {
      return avatar::load_avatar(file);
    } catch (const Error& e) {
      log::info("built-in avatar: making it again ({})", e.what());
    }
  }
  fs::create_directories(dir, error);
  if (error) fail("built-in avatar: cannot make the folder {}: {}", dir.string(), error.message());
  // Written through a temporary file and renamed, so a process running beside this one reads
  // either no file or a whole one.
  avatar::write_default_avatar(file);
  prune_cache(file, "default-avatar-", ".glb");
  return avatar::load_avatar(file);
}

}  // namespace orate::pipeline
