// Shared between the glTF reader and the VRM/humanoid code (not public).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "orate/avatar/avatar.hpp"

namespace orate::avatar {

// Reads the `VRM` (0.x) or `VRMC_vrm` (1.0) extension into avatar.humanoid and
// avatar.expressions. `instances[m]` lists the avatar meshes made from glTF mesh m.
void read_vrm(const nlohmann::json& document, Avatar& avatar,
              const std::vector<std::vector<int>>& instances, const std::string& name);

// Maps humanoid bones from joint names (Mixamo / Ready Player Me, ZEGGS, Bandai, CMU, VRoid)
// with motion's rig tables; leaves the humanoid empty when nothing matches.
void map_humanoid_by_names(Avatar& avatar);

// Lower-case ASCII letters and digits only: "J_Adj_L_FaceEye" -> "jadjlfaceeye".
std::string normalized_name(std::string_view name);

}  // namespace orate::avatar
