// Shared between the glTF reader and the VRM/humanoid code (not public).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "orate/avatar/avatar.hpp"

namespace orate::avatar {

// A glTF file split into its JSON text and, for a GLB, its BIN chunk (empty when absent); both
// view `bytes`. Throws orate::Error naming `name` for a truncated or damaged GLB, or a file that
// is neither GLB nor a JSON object.
struct GltfParts {
  std::string_view json;
  std::span<const std::uint8_t> bin;
  bool binary = false;
};
GltfParts split_gltf(std::span<const std::uint8_t> bytes, const std::string& name);

// A GLB of `json_text` (padded with spaces) and `bin` (padded with zeros; no BIN chunk when
// empty).
std::vector<std::uint8_t> build_glb(const std::string& json_text, std::span<const std::uint8_t> bin);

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
