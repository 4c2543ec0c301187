// The built-in avatar as a file: avatar::generate_default_avatar() written as a GLB into the cache
// folder (cache_directory(), else the system's temporary folder) the first time it is needed and
// reused after (file default-avatar-FINGERPRINT.glb: avatar::default_avatar_fingerprint(), which
// changes with the code that makes it). orate animate, render and say use it when no --avatar is
// given.
//
//   orate::avatar::Avatar avatar = orate::pipeline::load_default_avatar();  // about 3 s the first time
#pragma once

#include "orate/avatar/avatar.hpp"

namespace orate::pipeline {

// The cached file loaded (Avatar::source is its path, so write_animated_glb can copy it), made
// first when it is missing or damaged. Throws orate::Error when it can be neither read nor written.
avatar::Avatar load_default_avatar();

}  // namespace orate::pipeline
