// Builds small glTF binaries by hand for the avatar tests: a JSON document plus one BIN buffer.
//
//   GlbBuilder glb;
//   int positions = glb.add_accessor(glb.add_view(triangle_positions()), kFloat, 3, "VEC3");
//   glb.json["meshes"] = ...;
//   std::vector<std::uint8_t> bytes = glb.bytes();
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

namespace orate::avatar::test {

// glTF componentType values.
inline constexpr int kByte = 5120;
inline constexpr int kUnsignedByte = 5121;
inline constexpr int kShort = 5122;
inline constexpr int kUnsignedShort = 5123;
inline constexpr int kUnsignedInt = 5125;
inline constexpr int kFloat = 5126;

class GlbBuilder {
 public:
  nlohmann::json json = {{"asset", {{"version", "2.0"}, {"generator", "orate tests"}}}};
  std::vector<std::uint8_t> bin;

  // Appends raw bytes (4-byte aligned) and returns the new bufferView's index.
  template <typename T>
  int add_view(std::span<const T> data, int buffer = 0, int stride = 0) {
    return add_raw_view(reinterpret_cast<const std::uint8_t*>(data.data()), data.size_bytes(),
                        buffer, stride);
  }
  template <typename T>
  int add_view(const std::vector<T>& data, int buffer = 0, int stride = 0) {
    return add_view(std::span<const T>(data), buffer, stride);
  }

  int add_raw_view(const std::uint8_t* data, std::size_t size, int buffer = 0, int stride = 0) {
    while (bin.size() % 4) bin.push_back(0);
    nlohmann::json view = {{"buffer", buffer}, {"byteOffset", bin.size()}, {"byteLength", size}};
    if (stride) view["byteStride"] = stride;
    bin.insert(bin.end(), data, data + size);
    return push("bufferViews", view);
  }

  int add_accessor(int view, int component_type, std::size_t count, const std::string& type,
                   bool normalized = false) {
    nlohmann::json accessor = {
        {"bufferView", view}, {"componentType", component_type}, {"count", count}, {"type", type}};
    if (normalized) accessor["normalized"] = true;
    return push("accessors", accessor);
  }

  int push(const std::string& key, nlohmann::json value) {
    if (!json.contains(key)) json[key] = nlohmann::json::array();
    json[key].push_back(std::move(value));
    return static_cast<int>(json[key].size()) - 1;
  }

  // The GLB file: header, JSON chunk, BIN chunk (buffer 0 is given its byteLength here).
  std::vector<std::uint8_t> bytes() const {
    auto document = json;
    auto padded_bin = bin;
    while (padded_bin.size() % 4) padded_bin.push_back(0);
    if (!document.contains("buffers")) document["buffers"] = nlohmann::json::array({{}});
    document["buffers"][0]["byteLength"] = padded_bin.size();
    std::string text = document.dump();
    while (text.size() % 4) text += ' ';
    std::vector<std::uint8_t> out;
    auto put = [&out](std::uint32_t v) {
      std::uint8_t b[4];
      std::memcpy(b, &v, 4);
      out.insert(out.end(), b, b + 4);
    };
    put(0x46546C67);
    put(2);
    put(static_cast<std::uint32_t>(12 + 8 + text.size() +
                                   (padded_bin.empty() ? 0 : 8 + padded_bin.size())));
    put(static_cast<std::uint32_t>(text.size()));
    put(0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    if (!padded_bin.empty()) {
      put(static_cast<std::uint32_t>(padded_bin.size()));
      put(0x004E4942);
      out.insert(out.end(), padded_bin.begin(), padded_bin.end());
    }
    return out;
  }

  void write(const std::filesystem::path& path) const {
    auto data = bytes();
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
  }
};

// One triangle in the XY plane, 1 m wide, with normals +Z and UVs.
inline std::vector<float> triangle_positions() { return {0, 0, 0, 1, 0, 0, 0, 1, 0}; }
inline std::vector<float> triangle_normals() { return {0, 0, 1, 0, 0, 1, 0, 0, 1}; }
inline std::vector<float> triangle_uvs() { return {0, 0, 1, 0, 0, 1}; }
inline std::vector<std::uint16_t> triangle_indices() { return {0, 1, 2}; }

// A skinned triangle: two joints (root "Hips" and child "Spine"), every vertex on joint 0,
// two morph targets named by mesh.extras.targetNames, a material with a base-colour factor.
// Returns the builder so tests can add to it (VRM, textures, extensions).
inline GlbBuilder skinned_triangle(std::vector<std::string> target_names = {"jawOpen", "smile"},
                                   bool with_skin = true) {
  GlbBuilder glb;
  int pos = glb.add_accessor(glb.add_view(triangle_positions()), kFloat, 3, "VEC3");
  glb.json["accessors"][pos]["min"] = {0, 0, 0};
  glb.json["accessors"][pos]["max"] = {1, 1, 0};
  int nrm = glb.add_accessor(glb.add_view(triangle_normals()), kFloat, 3, "VEC3");
  int uv = glb.add_accessor(glb.add_view(triangle_uvs()), kFloat, 3, "VEC2");
  int idx = glb.add_accessor(glb.add_view(triangle_indices()), kUnsignedShort, 3, "SCALAR");
  nlohmann::json attributes = {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}};
  if (with_skin) {
    std::vector<std::uint8_t> joints(12, 0);
    std::vector<float> weights = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    attributes["JOINTS_0"] = glb.add_accessor(glb.add_view(joints), kUnsignedByte, 3, "VEC4");
    attributes["WEIGHTS_0"] = glb.add_accessor(glb.add_view(weights), kFloat, 3, "VEC4");
  }
  nlohmann::json primitive = {{"attributes", attributes}, {"indices", idx}, {"material", 0}};
  nlohmann::json targets = nlohmann::json::array();
  for (std::size_t t = 0; t < target_names.size(); ++t) {
    std::vector<float> deltas(9, 0.0f);
    deltas[1] = 0.1f * static_cast<float>(t + 1);  // vertex 0 moves up
    const int accessor = glb.add_accessor(glb.add_view(deltas), kFloat, 3, "VEC3");
    glb.json["accessors"][accessor]["min"] = {0, 0, 0};  // glTF requires POSITION bounds
    glb.json["accessors"][accessor]["max"] = {0, deltas[1], 0};
    targets.push_back({{"POSITION", accessor}});
  }
  if (!targets.empty()) primitive["targets"] = targets;
  nlohmann::json mesh = {{"name", "Body"}, {"primitives", {primitive}}};
  if (!target_names.empty()) mesh["extras"] = {{"targetNames", target_names}};
  glb.push("meshes", mesh);
  glb.push("materials", {{"name", "Skin"},
                         {"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.25, 1.0, 1.0}}}}});
  // Nodes: 0 Armature -> 1 Hips -> 2 Spine; 3 the mesh.
  glb.push("nodes", {{"name", "Armature"}, {"children", {1}}});
  glb.push("nodes", {{"name", "Hips"}, {"translation", {0, 1, 0}}, {"children", {2}}});
  glb.push("nodes", {{"name", "Spine"}, {"translation", {0, 0.2, 0}}});
  nlohmann::json mesh_node = {{"name", "BodyMesh"}, {"mesh", 0}};
  if (with_skin) {
    // Inverse bind matrices: inverse of each joint's rest world transform (translations only).
    std::vector<float> ibm(32, 0.0f);
    for (int j = 0; j < 2; ++j)
      for (int d = 0; d < 4; ++d) ibm[static_cast<std::size_t>(j * 16 + d * 5)] = 1.0f;
    ibm[13] = -1.0f;         // joint 0 (Hips) at y = 1
    ibm[16 + 13] = -1.2f;    // joint 1 (Spine) at y = 1.2
    int ibm_accessor = glb.add_accessor(glb.add_view(ibm), kFloat, 2, "MAT4");
    glb.push("skins", {{"name", "Rig"}, {"joints", {1, 2}}, {"inverseBindMatrices", ibm_accessor}});
    mesh_node["skin"] = 0;
  }
  glb.push("nodes", mesh_node);
  glb.json["scenes"] = {{{"nodes", {0, 3}}}};
  glb.json["scene"] = 0;
  return glb;
}

}  // namespace orate::avatar::test
