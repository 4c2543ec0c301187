// A human-readable report of what an avatar has, for `orate avatar info FILE`.
//
//   Avatar avatar = load_avatar("brunette-t.glb");
//   AvatarReport report = describe(avatar);
//   std::cout << format_report(report);
//   if (report.missing_arkit.empty()) ...
#pragma once

#include <string>
#include <vector>

#include "orate/avatar/avatar.hpp"

namespace orate::avatar {

struct AvatarReport {
  std::vector<std::string> present_humanoid;  // canonical bone names mapped
  std::vector<std::string> missing_humanoid;  // canonical bone names not mapped
  std::vector<std::string> missing_required_humanoid;
  std::vector<std::string> present_arkit;   // of the 52 ARKit names
  std::vector<std::string> missing_arkit;
  std::vector<std::string> present_visemes;  // of the 15 Oculus viseme_* names
  std::vector<std::string> missing_visemes;
  std::vector<std::string> other_targets;    // morph targets in neither list
  Bounds bounds;
};

AvatarReport describe(const Avatar& avatar);
// Multi-line text: meshes, counts, skins, humanoid, morph targets, visemes, expressions,
// materials, textures, extensions, bounds (metres).
std::string format_report(const Avatar& avatar, const AvatarReport& report);

}  // namespace orate::avatar
