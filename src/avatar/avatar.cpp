#include "orate/avatar/avatar.hpp"

#include <limits>

#include "orate/avatar/posing.hpp"
#include "orate/core/error.hpp"

namespace orate::avatar {

Eigen::Affine3f Node::local_transform() const {
  Eigen::Affine3f t = Eigen::Affine3f::Identity();
  t.translate(translation);
  t.rotate(rotation);
  t.scale(scale);
  return t;
}

std::optional<int> Humanoid::find(motion::Bone bone) const {
  int node = nodes[static_cast<std::size_t>(bone)];
  return node >= 0 ? std::optional<int>(node) : std::nullopt;
}

int Humanoid::require(motion::Bone bone) const {
  if (auto node = find(bone)) return *node;
  fail("avatar has no humanoid bone '{}'", motion::bone_name(bone));
}

int Humanoid::mapped_count() const {
  int count = 0;
  for (int node : nodes) count += node >= 0 ? 1 : 0;
  return count;
}

std::vector<motion::Bone> Humanoid::missing_required() const {
  std::vector<motion::Bone> missing;
  for (auto bone : motion::required_bones())
    if (!find(bone)) missing.push_back(bone);
  return missing;
}

std::string_view to_string(Humanoid::Source source) {
  switch (source) {
    case Humanoid::Source::vrm0: return "VRM 0.x";
    case Humanoid::Source::vrm1: return "VRM 1.0";
    case Humanoid::Source::names: return "joint names";
    case Humanoid::Source::none: break;
  }
  return "none";
}

std::vector<std::string> Avatar::morph_target_names() const {
  std::vector<std::string> names;
  for (const auto& mesh : meshes)
    for (const auto& name : mesh.target_names)
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  return names;
}

std::vector<MorphTargetRef> Avatar::morph_targets_named(std::string_view name) const {
  std::vector<MorphTargetRef> refs;
  for (std::size_t m = 0; m < meshes.size(); ++m)
    for (std::size_t t = 0; t < meshes[m].target_names.size(); ++t)
      if (meshes[m].target_names[t] == name)
        refs.push_back({static_cast<int>(m), static_cast<int>(t)});
  return refs;
}

bool Avatar::has_morph_target(std::string_view name) const {
  for (const auto& mesh : meshes)
    for (const auto& target : mesh.target_names)
      if (target == name) return true;
  return false;
}

const Expression* Avatar::find_expression(std::string_view name) const {
  for (const auto& expression : expressions)
    if (expression.name == name) return &expression;
  return nullptr;
}

std::optional<int> Avatar::find_node(std::string_view name) const {
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].name == name) return static_cast<int>(i);
  return std::nullopt;
}

std::vector<Eigen::Affine3f> Avatar::rest_world_transforms() const {
  return world_transforms(nodes);
}

Bounds Avatar::rest_bounds() const {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  Bounds bounds{Vec3::Constant(kInf), Vec3::Constant(-kInf)};
  std::vector<PosedMesh> posed;
  pose_meshes(*this, rest_frame(*this), posed);
  for (const PosedMesh& mesh : posed)
    for (const PosedPrimitive& primitive : mesh.primitives)
      for (const Vec3& p : primitive.positions) {
        bounds.min = bounds.min.cwiseMin(p);
        bounds.max = bounds.max.cwiseMax(p);
      }
  if (!std::isfinite(bounds.min.x())) return Bounds{};
  return bounds;
}

std::size_t Avatar::vertex_count() const {
  std::size_t count = 0;
  for (const auto& mesh : meshes)
    for (const auto& primitive : mesh.primitives) count += primitive.vertex_count();
  return count;
}

std::size_t Avatar::triangle_count() const {
  std::size_t count = 0;
  for (const auto& mesh : meshes)
    for (const auto& primitive : mesh.primitives) count += primitive.triangle_count();
  return count;
}

void require_skinned(const Avatar& avatar) {
  if (avatar.skins.empty())
    fail("{}: has no skin; orate animates skinned avatars (a glTF skin binding the meshes to a "
         "skeleton)", avatar.source);
  for (const auto& mesh : avatar.meshes)
    if (mesh.skin >= 0) return;
  fail("{}: has a skin but no mesh uses it; orate animates skinned meshes", avatar.source);
}

void require_humanoid(const Avatar& avatar) {
  auto missing = avatar.humanoid.missing_required();
  if (missing.empty()) return;
  std::string list;
  for (auto bone : missing) list += (list.empty() ? "" : ", ") + std::string(motion::bone_name(bone));
  if (avatar.humanoid.mapped_count() == 0)
    fail("{}: no humanoid bones (no VRM humanoid and no joint names orate recognises): missing {}",
         avatar.source, list);
  fail("{}: humanoid skeleton is incomplete ({}): missing {}", avatar.source,
       to_string(avatar.humanoid.source), list);
}

}  // namespace orate::avatar
