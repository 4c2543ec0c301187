// Avatars: glTF 2.0 / GLB / VRM files read into an immutable runtime asset (meshes, skins, morph
// targets, materials with decoded RGBA8 textures, the humanoid bone map and expressions).
//
//   orate::avatar::Avatar avatar = orate::avatar::load_avatar("brunette-t.glb");
//   orate::avatar::require_skinned(avatar);                  // throws when it cannot be animated
//   int head = avatar.humanoid.require(orate::motion::Bone::head);      // node index
//   for (const auto& ref : avatar.morph_targets_named("jawOpen"))
//     avatar.meshes[ref.mesh].primitives[0].targets[ref.target];      // deltas in that mesh
//   std::vector<Eigen::Affine3f> world = avatar.rest_world_transforms(); // one per node
//
// Loading understands KHR_mesh_quantization (normalised integer attributes),
// EXT_meshopt_compression (decoded with meshoptimizer), EXT_texture_webp (libwebp), VRM 0.x (`VRM`)
// and VRM 1.0 (`VRMC_vrm`). A required extension outside that list, a damaged container, an
// accessor outside its buffer or an image that fails to decode is an orate::Error naming the file
// and what is wrong. Lengths are in the file's unit, which glTF fixes at metres; +Y is up.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "orate/motion/bone_map.hpp"

namespace orate::avatar {

using Vec2 = Eigen::Vector2f;
using Vec3 = Eigen::Vector3f;
using Vec4 = Eigen::Vector4f;
using Quat = Eigen::Quaternionf;
using Mat4 = Eigen::Matrix4f;

// A node of the scene graph with its rest pose, as the file gives it (a matrix is split into TRS).
struct Node {
  std::string name;
  int parent = -1;  // node index; -1 for a root
  std::vector<int> children;
  Vec3 translation = Vec3::Zero();
  Quat rotation = Quat::Identity();
  Vec3 scale = Vec3::Ones();
  int mesh = -1;  // index into Avatar::meshes, -1 when the node carries none

  Eigen::Affine3f local_transform() const;
};

// One morph target of a primitive: per-vertex offsets added with the target's weight.
struct MorphTarget {
  std::vector<Vec3> position_deltas;  // one per vertex
  std::vector<Vec3> normal_deltas;    // one per vertex, or empty
};

// Per-vertex attributes and triangles; every attribute is decoded to float (or uint16 joints),
// whatever its storage (quantised, normalised, meshopt-compressed).
struct Primitive {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;  // empty when the file has none
  std::vector<Vec2> uvs;      // TEXCOORD_0, empty when absent
  // JOINTS_0 / WEIGHTS_0: indices into the skin's joint list and their weights; empty when the
  // mesh is not skinned.
  std::vector<std::array<std::uint16_t, 4>> joints;
  std::vector<Vec4> weights;
  std::vector<std::uint32_t> indices;  // three per triangle (non-indexed meshes get 0..n-1)
  int material = -1;                   // index into Avatar::materials, -1 for the default
  std::vector<MorphTarget> targets;    // in the mesh's target order (Mesh::target_names)

  std::size_t vertex_count() const { return positions.size(); }
  std::size_t triangle_count() const { return indices.size() / 3; }
};

// A mesh as placed by a node (a glTF mesh used by two nodes appears twice).
struct Mesh {
  std::string name;
  int node = -1;  // the node that places it
  int skin = -1;  // index into Avatar::skins, -1 when rigid
  std::vector<Primitive> primitives;
  std::vector<std::string> target_names;  // one per morph target; "target_N" when unnamed
  std::vector<float> default_weights;     // one per morph target
};

struct Skin {
  std::string name;
  std::vector<int> joints;  // node indices; JOINTS_0 values index this list
  std::vector<Mat4> inverse_bind_matrices;  // one per joint
  int skeleton = -1;        // the skin's root node, when the file names one
};

struct Texture {
  std::string name;
  std::string mime_type;  // "image/png", "image/jpeg", "image/webp"
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  // width * height * 4 bytes, rows top to bottom
};

enum class AlphaMode { opaque, mask, blend };

struct Material {
  std::string name;
  Vec4 base_color_factor = Vec4::Ones();  // linear RGBA
  int base_color_texture = -1;            // index into Avatar::textures, -1 when none
  int base_color_uv_set = 0;              // TEXCOORD_n the texture reads
  int normal_texture = -1;                // index into Avatar::textures, -1 when none
  float metallic_factor = 1.0f;
  float roughness_factor = 1.0f;
  AlphaMode alpha_mode = AlphaMode::opaque;
  float alpha_cutoff = 0.5f;
  bool double_sided = false;
};

// Where a named morph target lives: mesh index and target index within that mesh.
struct MorphTargetRef {
  int mesh = -1;
  int target = -1;
};

// A VRM expression (blend shape group): a named set of weighted morph targets.
struct Expression {
  // Canonical (VRM 1.0 preset) name: aa ih ou ee oh blink blinkLeft blinkRight happy angry sad
  // relaxed surprised neutral lookUp lookDown lookLeft lookRight; custom ones keep their own.
  std::string name;
  bool preset = false;
  bool binary = false;  // VRM isBinary: weights snap to 0 or 1
  struct Bind {
    MorphTargetRef target;
    float weight = 1.0f;  // [0, 1] (VRM 0.x's 0..100 is rescaled)
  };
  std::vector<Bind> binds;
};

// Which node plays each canonical humanoid bone (motion::Bone, VRM 1.0's list), plus the eyes and
// jaw, which VRM has and the body skeleton does not.
struct Humanoid {
  enum class Source { none, vrm0, vrm1, names };
  Source source = Source::none;
  std::optional<motion::Rig> rig;  // for Source::names: the naming convention recognised
  std::array<int, motion::kBoneCount> nodes{};
  int left_eye = -1;
  int right_eye = -1;
  int jaw = -1;

  Humanoid() { nodes.fill(-1); }
  std::optional<int> find(motion::Bone bone) const;
  // Node index; throws orate::Error naming the bone when it is unmapped.
  int require(motion::Bone bone) const;
  int mapped_count() const;
  std::vector<motion::Bone> missing_required() const;  // motion::required_bones() not mapped
};
std::string_view to_string(Humanoid::Source source);  // "none", "VRM 0.x", "VRM 1.0", "names"

struct Bounds {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
  Vec3 size() const { return max - min; }
  Vec3 center() const { return (min + max) * 0.5f; }
};

class Avatar {
 public:
  std::string source;  // the file it came from (for messages)
  std::vector<Node> nodes;
  std::vector<int> scene_roots;  // nodes of the default scene
  std::vector<Mesh> meshes;
  std::vector<Skin> skins;
  std::vector<Material> materials;
  std::vector<Texture> textures;  // one per glTF image (materials index these)
  std::vector<Expression> expressions;
  Humanoid humanoid;
  std::vector<std::string> extensions_used;
  std::vector<std::string> extensions_required;
  std::string generator;  // asset.generator

  // Every distinct morph target name, in first-seen order (mesh order, then target order).
  std::vector<std::string> morph_target_names() const;
  // Every mesh target with that exact name (head, teeth and eyes may each have "jawOpen").
  std::vector<MorphTargetRef> morph_targets_named(std::string_view name) const;
  bool has_morph_target(std::string_view name) const;
  const Expression* find_expression(std::string_view name) const;
  std::optional<int> find_node(std::string_view name) const;  // exact name

  // World transforms of every node in the rest pose.
  std::vector<Eigen::Affine3f> rest_world_transforms() const;
  // Bounds of every vertex in the rest pose (skinned vertices through their joints).
  Bounds rest_bounds() const;
  std::size_t vertex_count() const;
  std::size_t triangle_count() const;
};

struct LoadOptions {
  // Decode textures into RGBA8 (default true). Off, Texture::rgba stays empty; width/height are
  // still read for WebP (from its header) and stay 0 for PNG/JPEG.
  bool decode_textures = true;
};

// Reads a .glb, .gltf or .vrm file. Throws orate::Error naming the file and the fault.
Avatar load_avatar(const std::filesystem::path& path, const LoadOptions& options = {});
// The same from memory (GLB or glTF JSON; a .gltf's external files resolve against base_dir).
Avatar load_avatar_from_memory(std::span<const std::uint8_t> bytes, const std::string& name,
                               const std::filesystem::path& base_dir = {},
                               const LoadOptions& options = {});

// Avatars for rendering and animation need a skin and a humanoid skeleton: throws orate::Error
// ("FILE: has no skin; ...", "FILE: no humanoid bones: missing hips, ...") otherwise.
void require_skinned(const Avatar& avatar);
void require_humanoid(const Avatar& avatar);

}  // namespace orate::avatar
