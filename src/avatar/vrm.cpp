// VRM 0.x (`VRM`) and 1.0 (`VRMC_vrm`) humanoid and expressions, and the name-based humanoid
// mapping for plain glTF avatars.
#include <algorithm>
#include <cctype>
#include <map>

#include "gltf_internal.hpp"
#include "orate/core/strings.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/skeleton.hpp"

namespace orate::avatar {

using json = nlohmann::json;
using motion::Bone;

std::string normalized_name(std::string_view name) {
  std::string out;
  for (char c : name)
    if (std::isalnum(static_cast<unsigned char>(c)))
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

namespace {

// Bones VRM has that motion::Bone (the body skeleton's list) does not.
enum class HeadExtra { left_eye, right_eye, jaw };

std::optional<HeadExtra> head_extra(std::string_view vrm_name) {
  auto n = normalized_name(vrm_name);
  if (n == "lefteye") return HeadExtra::left_eye;
  if (n == "righteye") return HeadExtra::right_eye;
  if (n == "jaw") return HeadExtra::jaw;
  return std::nullopt;
}

// VRM 0.x names its thumb bones proximal/intermediate/distal; VRM 1.0 (and motion::Bone) call
// the same three metacarpal/proximal/distal.
std::optional<Bone> vrm0_bone(std::string_view name) {
  std::string n(name);
  for (const char* side : {"left", "right"}) {
    std::string thumb = std::string(side) + "Thumb";
    if (n == thumb + "Proximal") return motion::parse_bone_name(thumb + "Metacarpal");
    if (n == thumb + "Intermediate") return motion::parse_bone_name(thumb + "Proximal");
  }
  return motion::parse_bone_name(n);
}

void set_bone(Avatar& avatar, std::string_view bone_name, int node, bool vrm0,
              const std::string& where) {
  if (node < 0 || static_cast<std::size_t>(node) >= avatar.nodes.size())
    fail("{}: humanoid bone '{}' names node {}, which does not exist", where, bone_name, node);
  auto& humanoid = avatar.humanoid;
  if (auto extra = head_extra(bone_name)) {
    if (*extra == HeadExtra::left_eye) humanoid.left_eye = node;
    if (*extra == HeadExtra::right_eye) humanoid.right_eye = node;
    if (*extra == HeadExtra::jaw) humanoid.jaw = node;
    return;
  }
  auto bone = vrm0 ? vrm0_bone(bone_name) : motion::parse_bone_name(bone_name);
  if (bone) humanoid.nodes[static_cast<std::size_t>(*bone)] = node;
}

// VRM 0.x preset names to the VRM 1.0 names used throughout orate.
std::string vrm0_preset(std::string_view preset) {
  static const std::map<std::string, std::string, std::less<>> kNames = {
      {"a", "aa"},          {"i", "ih"},           {"u", "ou"},
      {"e", "ee"},          {"o", "oh"},           {"blink", "blink"},
      {"blink_l", "blinkLeft"}, {"blink_r", "blinkRight"}, {"joy", "happy"},
      {"angry", "angry"},   {"sorrow", "sad"},     {"fun", "relaxed"},
      {"surprised", "surprised"}, {"neutral", "neutral"}, {"lookup", "lookUp"},
      {"lookdown", "lookDown"}, {"lookleft", "lookLeft"}, {"lookright", "lookRight"}};
  auto it = kNames.find(ascii_lower(preset));
  return it == kNames.end() ? std::string{} : it->second;
}

int json_int(const json& object, const char* key, int fallback = -1) {
  auto it = object.find(key);
  return it != object.end() && it->is_number() ? it->get<int>() : fallback;
}

float json_float(const json& object, const char* key, float fallback) {
  auto it = object.find(key);
  return it != object.end() && it->is_number() ? it->get<float>() : fallback;
}

void check_target(const Avatar& avatar, int mesh, int target, const std::string& where) {
  const auto& m = avatar.meshes[static_cast<std::size_t>(mesh)];
  if (target < 0 || static_cast<std::size_t>(target) >= m.target_names.size())
    fail("{}: morph target {} of mesh '{}' does not exist ({} targets)", where, target, m.name,
         m.target_names.size());
}

void read_vrm0(const json& vrm, Avatar& avatar, const std::vector<std::vector<int>>& instances,
               const std::string& name) {
  auto where = name + ": VRM";
  if (auto bones = vrm.find("humanoid"); bones != vrm.end() && bones->contains("humanBones")) {
    for (const auto& bone : (*bones)["humanBones"]) {
      if (!bone.is_object() || !bone.contains("bone")) continue;
      set_bone(avatar, bone["bone"].get<std::string>(), json_int(bone, "node"), true, where);
    }
  }
  const json* groups = nullptr;
  if (auto master = vrm.find("blendShapeMaster"); master != vrm.end())
    if (auto g = master->find("blendShapeGroups"); g != master->end() && g->is_array()) groups = &*g;
  if (!groups) return;
  for (const auto& group : *groups) {
    Expression expression;
    std::string preset = vrm0_preset(group.value("presetName", std::string{}));
    expression.preset = !preset.empty();
    expression.name = expression.preset ? preset : group.value("name", std::string{});
    expression.binary = group.value("isBinary", false);
    if (auto binds = group.find("binds"); binds != group.end() && binds->is_array()) {
      for (const auto& bind : *binds) {
        int mesh = json_int(bind, "mesh");
        int index = json_int(bind, "index");
        if (mesh < 0 || static_cast<std::size_t>(mesh) >= instances.size())
          fail("{}: blend shape group '{}' binds mesh {}, which does not exist", where,
               expression.name, mesh);
        // VRM 0.x weights run 0..100.
        float weight = json_float(bind, "weight", 100.0f) / 100.0f;
        for (int instance : instances[static_cast<std::size_t>(mesh)]) {
          check_target(avatar, instance, index, where);
          expression.binds.push_back({{instance, index}, weight});
        }
      }
    }
    avatar.expressions.push_back(std::move(expression));
  }
}

void read_vrm1(const json& vrm, Avatar& avatar, const std::string& name) {
  auto where = name + ": VRMC_vrm";
  if (auto humanoid = vrm.find("humanoid"); humanoid != vrm.end()) {
    if (auto bones = humanoid->find("humanBones"); bones != humanoid->end() && bones->is_object())
      for (const auto& [bone, value] : bones->items())
        if (value.is_object()) set_bone(avatar, bone, json_int(value, "node"), false, where);
  }
  auto expressions = vrm.find("expressions");
  if (expressions == vrm.end() || !expressions->is_object()) return;
  for (const char* kind : {"preset", "custom"}) {
    auto list = expressions->find(kind);
    if (list == expressions->end() || !list->is_object()) continue;
    for (const auto& [expression_name, value] : list->items()) {
      Expression expression;
      expression.name = expression_name;
      expression.preset = std::string_view(kind) == "preset";
      expression.binary = value.value("isBinary", false);
      if (auto binds = value.find("morphTargetBinds"); binds != value.end() && binds->is_array()) {
        for (const auto& bind : *binds) {
          int node = json_int(bind, "node");
          if (node < 0 || static_cast<std::size_t>(node) >= avatar.nodes.size() ||
              avatar.nodes[static_cast<std::size_t>(node)].mesh < 0)
            fail("{}: expression '{}' binds node {}, which has no mesh", where, expression_name,
                 node);
          int mesh = avatar.nodes[static_cast<std::size_t>(node)].mesh;
          int index = json_int(bind, "index");
          check_target(avatar, mesh, index, where);
          expression.binds.push_back({{mesh, index}, json_float(bind, "weight", 1.0f)});
        }
      }
      avatar.expressions.push_back(std::move(expression));
    }
  }
}

}  // namespace

void read_vrm(const json& document, Avatar& avatar, const std::vector<std::vector<int>>& instances,
              const std::string& name) {
  auto extensions = document.find("extensions");
  if (extensions == document.end() || !extensions->is_object()) return;
  if (auto vrm1 = extensions->find("VRMC_vrm"); vrm1 != extensions->end() && vrm1->is_object()) {
    read_vrm1(*vrm1, avatar, name);
    avatar.humanoid.source = Humanoid::Source::vrm1;
  } else if (auto vrm0 = extensions->find("VRM"); vrm0 != extensions->end() && vrm0->is_object()) {
    read_vrm0(*vrm0, avatar, instances, name);
    avatar.humanoid.source = Humanoid::Source::vrm0;
  }
}

void map_humanoid_by_names(Avatar& avatar) {
  // Candidates: the skins' joints when there are skins (so mesh nodes such as Ready Player Me's
  // "EyeLeft" are not taken for bones), every node otherwise.
  std::vector<bool> candidate(avatar.nodes.size(), avatar.skins.empty());
  for (const auto& skin : avatar.skins)
    for (int joint : skin.joints) candidate[static_cast<std::size_t>(joint)] = true;

  // motion::Skeleton wants parents before children: walk the hierarchy depth first.
  motion::Skeleton skeleton;
  std::vector<int> node_of_joint;
  std::vector<int> joint_of_node(avatar.nodes.size(), -1);
  std::vector<std::pair<int, int>> stack;  // node, nearest candidate ancestor's joint
  for (auto it = avatar.scene_roots.rbegin(); it != avatar.scene_roots.rend(); ++it)
    stack.emplace_back(*it, -1);
  std::vector<bool> visited(avatar.nodes.size(), false);
  while (!stack.empty()) {
    auto [node, parent_joint] = stack.back();
    stack.pop_back();
    if (node < 0 || static_cast<std::size_t>(node) >= avatar.nodes.size() ||
        visited[static_cast<std::size_t>(node)])
      continue;
    visited[static_cast<std::size_t>(node)] = true;
    const auto& n = avatar.nodes[static_cast<std::size_t>(node)];
    int joint = parent_joint;
    if (candidate[static_cast<std::size_t>(node)]) {
      std::string joint_name = n.name.empty() ? "node_" + std::to_string(node) : n.name;
      if (skeleton.find(joint_name)) joint_name += "#" + std::to_string(node);
      joint = skeleton.add_joint({.name = joint_name,
                                  .parent = parent_joint,
                                  .offset = n.translation.cast<double>()});
      node_of_joint.push_back(node);
      joint_of_node[static_cast<std::size_t>(node)] = joint;
    }
    for (auto c = n.children.rbegin(); c != n.children.rend(); ++c) stack.emplace_back(*c, joint);
  }
  if (skeleton.empty()) return;

  std::optional<motion::BoneMap> best;
  for (auto rig : motion::all_rigs()) {
    auto map = motion::map_bones(skeleton, rig);
    if (!best || map.mapped_count() > best->mapped_count()) best = map;
  }
  auto& humanoid = avatar.humanoid;
  if (best && best->mapped_count() > 0) {
    humanoid.source = Humanoid::Source::names;
    humanoid.rig = best->rig;
    for (auto bone : motion::all_bones())
      if (auto joint = best->find(bone))
        humanoid.nodes[static_cast<std::size_t>(bone)] = node_of_joint[static_cast<std::size_t>(*joint)];
  }
  // Eyes and jaw: names used by Mixamo/Ready Player Me, VRoid and Blender rigs.
  for (std::size_t node = 0; node < avatar.nodes.size(); ++node) {
    if (joint_of_node[node] < 0) continue;
    auto n = normalized_name(avatar.nodes[node].name);
    auto strip = [&n](std::string_view prefix) {
      if (n.starts_with(prefix)) n = n.substr(prefix.size());
    };
    strip("mixamorig");
    if (n == "lefteye" || n == "eyel" || n == "jadjlfaceeye" || n == "eyeleft")
      humanoid.left_eye = static_cast<int>(node);
    if (n == "righteye" || n == "eyer" || n == "jadjrfaceeye" || n == "eyeright")
      humanoid.right_eye = static_cast<int>(node);
    if (n == "jaw" || n == "jbipcjaw" || n == "jawroot") humanoid.jaw = static_cast<int>(node);
  }
  if (humanoid.source == Humanoid::Source::none &&
      (humanoid.left_eye >= 0 || humanoid.right_eye >= 0 || humanoid.jaw >= 0))
    humanoid.source = Humanoid::Source::names;
}

}  // namespace orate::avatar
