// The avatar's skeleton and the animated GLB export; see animation_export.hpp.
#include "orate/avatar/animation_export.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>

#include "gltf_internal.hpp"
#include "orate/core/error.hpp"
#include "orate/core/file.hpp"

namespace orate::avatar {
namespace {

using Json = nlohmann::ordered_json;

constexpr std::size_t kMaxAvatarBytes = std::size_t{1} << 31;
constexpr double kMaxFps = 1000.0;
constexpr int kComponentFloat = 5126;

std::size_t u(int i) { return static_cast<std::size_t>(i); }

// The uniform scale a node's children inherit (the mean of its ancestors' and its own axes).
float inherited_scale(const Avatar& avatar, int node) {
  float scale = 1.0f;
  for (int at = node; at >= 0; at = avatar.nodes[u(at)].parent)
    scale *= avatar.nodes[u(at)].scale.mean();
  return scale;
}

struct Container {
  Json json;
  std::string bin;
};

Container read_container(const std::filesystem::path& file) {
  const std::string where = file.string();
  const std::string bytes = read_text_file(file, kMaxAvatarBytes);
  const GltfParts parts = split_gltf(
      {reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}, where);
  if (!parts.binary)
    fail("{}: not a binary glTF (.glb / .vrm) file; the animated export copies a self-contained "
         "avatar",
         where);
  Container c;
  c.json = Json::parse(parts.json, nullptr, false);
  if (c.json.is_discarded() || !c.json.is_object()) fail("{}: its JSON chunk is not valid JSON", where);
  c.bin.assign(reinterpret_cast<const char*>(parts.bin.data()), parts.bin.size());
  return c;
}

// Appends `values` (4-byte aligned) to the binary chunk and returns the accessor's index.
int add_accessor(Container& c, const std::vector<float>& values, int count, const char* type,
                 const std::vector<float>* min = nullptr, const std::vector<float>* max = nullptr) {
  while (c.bin.size() % 4 != 0) c.bin.push_back('\0');
  const std::size_t offset = c.bin.size();
  c.bin.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
  Json& views = c.json["bufferViews"];
  if (!views.is_array()) views = Json::array();
  views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(float)}});
  Json accessor = {{"bufferView", views.size() - 1}, {"componentType", kComponentFloat},
                   {"count", count}, {"type", type}};
  if (min) accessor["min"] = *min;
  if (max) accessor["max"] = *max;
  Json& accessors = c.json["accessors"];
  if (!accessors.is_array()) accessors = Json::array();
  accessors.push_back(std::move(accessor));
  return static_cast<int>(accessors.size() - 1);
}

void check_finite(const float* values, std::size_t count, const std::string& what) {
  for (std::size_t i = 0; i < count; ++i)
    if (!std::isfinite(values[i])) fail("animated GLB: {} has a non-finite value", what);
}

}  // namespace

AvatarSkeleton avatar_skeleton(const Avatar& avatar) {
  if (avatar.humanoid.mapped_count() == 0)
    fail("{}: no humanoid bones to animate (not a VRM and no known rig names)", avatar.source);
  // Every skin joint and humanoid bone, and their ancestors.
  std::vector<char> keep(avatar.nodes.size(), 0);
  const auto mark = [&](int node) {
    for (int at = node; at >= 0 && !keep[u(at)]; at = avatar.nodes[u(at)].parent) keep[u(at)] = 1;
  };
  for (const Skin& skin : avatar.skins)
    for (int joint : skin.joints) mark(joint);
  for (int node : avatar.humanoid.nodes)
    if (node >= 0) mark(node);
  for (int node : {avatar.humanoid.left_eye, avatar.humanoid.right_eye, avatar.humanoid.jaw})
    if (node >= 0) mark(node);

  AvatarSkeleton out;
  std::vector<int> joint_of_node(avatar.nodes.size(), -1);
  std::set<std::string> names;
  // Parents first: depth-first from the roots.
  std::vector<int> stack;
  for (std::size_t i = avatar.nodes.size(); i-- > 0;)
    if (avatar.nodes[i].parent < 0) stack.push_back(static_cast<int>(i));
  while (!stack.empty()) {
    const int node = stack.back();
    stack.pop_back();
    const Node& n = avatar.nodes[u(node)];
    for (auto it = n.children.rbegin(); it != n.children.rend(); ++it) stack.push_back(*it);
    if (!keep[u(node)]) continue;
    std::string name = n.name.empty() ? fmt::format("node_{}", node) : n.name;
    while (names.count(name)) name += fmt::format("_{}", node);
    names.insert(name);
    motion::Joint joint;
    joint.name = name;
    joint.parent = n.parent >= 0 ? joint_of_node[u(n.parent)] : -1;
    const float scale = n.parent >= 0 ? inherited_scale(avatar, n.parent) : 1.0f;
    joint.offset = (scale * n.translation).cast<double>();
    joint_of_node[u(node)] = out.skeleton.add_joint(std::move(joint));
    out.node_of_joint.push_back(node);
    out.parent_scale.push_back(scale);
    out.rest.rotations.push_back(n.rotation.cast<double>().normalized());
    out.rest.translations.push_back(out.skeleton.joint(joint_of_node[u(node)]).offset);
  }
  for (int b = 0; b < motion::kBoneCount; ++b) {
    const int node = avatar.humanoid.nodes[u(b)];
    if (node >= 0 && joint_of_node[u(node)] >= 0)
      out.bones.set(static_cast<motion::Bone>(b), joint_of_node[u(node)]);
  }
  return out;
}

void write_animated_glb(const Avatar& avatar, const AvatarAnimation& animation,
                        const std::filesystem::path& output) {
  if (!std::isfinite(animation.fps) || animation.fps <= 0.0 || animation.fps > kMaxFps)
    fail("animated GLB: fps {} is outside (0, {}]", animation.fps, kMaxFps);
  if (animation.frames < 1) fail("animated GLB: {} frames; at least 1 is needed", animation.frames);
  Container c = read_container(avatar.source);
  const std::string where = avatar.source;
  Json& buffers = c.json["buffers"];
  if (!buffers.is_array()) buffers = Json::array();
  if (buffers.empty()) buffers.push_back({{"byteLength", 0}});
  if (buffers[0].contains("uri"))
    fail("{}: its first buffer is an external file ('{}'); the animated export needs a "
         "self-contained .glb / .vrm",
         where, buffers[0]["uri"].is_string() ? buffers[0]["uri"].get<std::string>() : "?");
  Json& nodes = c.json["nodes"];
  const auto node_count = nodes.is_array() ? static_cast<int>(nodes.size()) : 0;
  const auto check_node = [&](int node, const char* what) {
    if (node < 0 || node >= node_count || node >= static_cast<int>(avatar.nodes.size()))
      fail("animated GLB: {} track names node {}, {} has {}", what, node, where, node_count);
  };

  const int frames = animation.frames;
  std::vector<float> times(u(frames));
  for (int f = 0; f < frames; ++f) times[u(f)] = static_cast<float>(f / animation.fps);
  const std::vector<float> time_min = {times.front()}, time_max = {times.back()};
  const int input = add_accessor(c, times, frames, "SCALAR", &time_min, &time_max);

  Json samplers = Json::array(), channels = Json::array();
  const auto add_channel = [&](int node, const char* path, int output_accessor) {
    samplers.push_back({{"input", input}, {"output", output_accessor}, {"interpolation", "LINEAR"}});
    channels.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", node}, {"path", path}}}});
  };
  std::vector<char> animated(u(node_count), 0);
  for (const NodeTrack& track : animation.nodes) {
    check_node(track.node, "a node");
    animated[u(track.node)] = 1;
    const std::string what = fmt::format("node {} ('{}')", track.node, avatar.nodes[u(track.node)].name);
    if (!track.rotations.empty()) {
      if (static_cast<int>(track.rotations.size()) != frames)
        fail("animated GLB: {} has {} rotations for {} frames", what, track.rotations.size(), frames);
      std::vector<float> values;
      values.reserve(u(frames) * 4);
      for (const Quat& q : track.rotations) {
        const Quat n = q.normalized();
        values.insert(values.end(), {n.x(), n.y(), n.z(), n.w()});
      }
      check_finite(values.data(), values.size(), what);
      add_channel(track.node, "rotation", add_accessor(c, values, frames, "VEC4"));
    }
    if (!track.translations.empty()) {
      if (static_cast<int>(track.translations.size()) != frames)
        fail("animated GLB: {} has {} translations for {} frames", what, track.translations.size(),
             frames);
      std::vector<float> values;
      values.reserve(u(frames) * 3);
      for (const Vec3& t : track.translations) values.insert(values.end(), {t.x(), t.y(), t.z()});
      check_finite(values.data(), values.size(), what);
      add_channel(track.node, "translation", add_accessor(c, values, frames, "VEC3"));
    }
  }
  for (const WeightTrack& track : animation.weights) {
    check_node(track.node, "a weight");
    const Json& node = nodes[u(track.node)];
    const Json* mesh = nullptr;
    if (node.contains("mesh") && node["mesh"].is_number_integer() && c.json["meshes"].is_array() &&
        node["mesh"].get<std::size_t>() < c.json["meshes"].size())
      mesh = &c.json["meshes"][node["mesh"].get<std::size_t>()];
    std::size_t targets = 0;
    if (mesh && (*mesh)["primitives"].is_array() && !(*mesh)["primitives"].empty() &&
        (*mesh)["primitives"][0].contains("targets"))
      targets = (*mesh)["primitives"][0]["targets"].size();
    if (track.targets < 1 || static_cast<std::size_t>(track.targets) != targets)
      fail("animated GLB: the weight track of node {} has {} targets, its mesh {}", track.node,
           track.targets, targets);
    if (track.weights.size() != u(frames) * targets)
      fail("animated GLB: the weight track of node {} has {} values for {} frames x {} targets",
           track.node, track.weights.size(), frames, targets);
    check_finite(track.weights.data(), track.weights.size(), fmt::format("node {}'s weights", track.node));
    add_channel(track.node, "weights", add_accessor(c, track.weights, frames * track.targets, "SCALAR"));
  }
  // glTF animates nodes given as translation, rotation and scale, not as a matrix.
  for (int i = 0; i < node_count; ++i) {
    Json& node = nodes[u(i)];
    if (!animated[u(i)] || !node.contains("matrix")) continue;
    const Node& n = avatar.nodes[u(i)];
    node.erase("matrix");
    node["translation"] = {n.translation.x(), n.translation.y(), n.translation.z()};
    node["rotation"] = {n.rotation.x(), n.rotation.y(), n.rotation.z(), n.rotation.w()};
    node["scale"] = {n.scale.x(), n.scale.y(), n.scale.z()};
  }
  if (!channels.empty()) {
    Json& animations = c.json["animations"];
    if (!animations.is_array()) animations = Json::array();
    animations.push_back({{"name", animation.name}, {"samplers", std::move(samplers)},
                          {"channels", std::move(channels)}});
  }
  while (c.bin.size() % 4 != 0) c.bin.push_back('\0');
  buffers[0]["byteLength"] = c.bin.size();

  const std::vector<std::uint8_t> glb = build_glb(
      c.json.dump(), {reinterpret_cast<const std::uint8_t*>(c.bin.data()), c.bin.size()});
  write_text_file(output, {reinterpret_cast<const char*>(glb.data()), glb.size()});
}

}  // namespace orate::avatar
