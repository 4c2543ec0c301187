// The built-in avatar as a file: avatar::generate_default_avatar() written as a GLB into the cache
// folder (cache_directory(), else the system's temporary folder) the first time it is needed and
// reused after (file default-avatar-FINGERPRINT.glb: avatar::default_avatar_fingerprint(), which
// changes with the code that makes it). orate animate, render and say use it when no --avatar is
// given.
//
//   std::filesystem::path glb = orate::pipeline::default_avatar_path();   // about 3 s the first time
//   orate::avatar::Avatar avatar = orate::avatar::load_avatar(glb);
#pragma once

#include <filesystem>

namespace orate::pipeline {

// Throws orate::Error when the file can be neither found nor written.
std::filesystem::path default_avatar_path();

}  // namespace orate::pipeline
