// The GLB writer; see glb_writer.hpp.
//
// PNG encoding uses Debian's compiled libstb (libstb-dev), as src/render does: the library holds
// the one copy of the stb_image_write implementation, so no translation unit of orate defines
// STB_IMAGE_WRITE_IMPLEMENTATION and the two modules cannot clash at link time.
#include "orate/avatar/glb_writer.hpp"

#include <stb_image_write.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <span>

#include "gltf_internal.hpp"
#include "orate/core/error.hpp"
#include "orate/core/file.hpp"

namespace orate::avatar {
namespace {

using Json = nlohmann::ordered_json;

// glTF enumerations: accessor.componentType, bufferView.target, sampler filters and wrapping.
constexpr int kUnsignedByte = 5121;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;
constexpr int kFloat = 5126;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
constexpr int kNoTarget = 0;  // sparse, inverse-bind-matrix and image views carry no target
constexpr int kLinear = 9729;
constexpr int kLinearMipmapLinear = 9987;
constexpr int kRepeat = 10497;

// Below this many vertices indices fit an unsigned short without reaching 65535, which WebGL
// reads as a primitive restart.
constexpr std::size_t kShortIndexVertices = 65536;
constexpr std::size_t kByteJoints = 256;  // joint indices below this fit an unsigned byte
constexpr int kInfluences = 4;            // JOINTS_0 / WEIGHTS_0 are VEC4

std::size_t u(int i) {
  return static_cast<std::size_t>(i);
}

std::size_t padded4(std::size_t n) {
  return (n + 3) & ~std::size_t{3};
}

// The components of every vector, one vector after another.
template <int N>
std::vector<float> flatten(const std::vector<Eigen::Matrix<float, N, 1>>& vectors) {
  std::vector<float> out;
  out.reserve(vectors.size() * N);
  for (const auto& v : vectors) out.insert(out.end(), v.data(), v.data() + N);
  return out;
}

void check_finite(std::span<const float> values, const std::string& what, std::string_view field) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      fail("{}: non-finite value ({}) in {} at component {}", what, values[i], field, i);
}

template <typename Derived>
void check_finite(const Eigen::DenseBase<Derived>& values, const std::string& what,
                  std::string_view field) {
  if (!values.allFinite()) fail("{}: {} is not finite", what, field);
}

void check_unit_range(float value, const std::string& what, std::string_view field) {
  if (!(value >= 0.0f && value <= 1.0f)) fail("{}: {} = {} is outside [0, 1]", what, field, value);
}

// Unsigned integers as little-endian values `width` bytes wide (1, 2 or 4), as glTF stores them.
std::vector<std::uint8_t> pack_unsigned(std::span<const std::uint32_t> values, std::size_t width) {
  std::vector<std::uint8_t> out(values.size() * width);
  for (std::size_t i = 0; i < values.size(); ++i)
    for (std::size_t b = 0; b < width; ++b)
      out[i * width + b] = static_cast<std::uint8_t>(values[i] >> (8 * b));
  return out;
}

// stb_image_write's output callback: appends to a byte vector.
void append_bytes(void* context, void* data, int size) {
  auto& out = *static_cast<std::vector<std::uint8_t>*>(context);
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  out.insert(out.end(), bytes, bytes + size);
}

// One GLB being built: the JSON parts and the binary buffer they point into.
class Encoder {
 public:
  Encoder(const Avatar& avatar, const GlbWriteOptions& options, std::string where)
      : avatar_(avatar), options_(options), where_(std::move(where)) {}

  std::vector<std::uint8_t> encode() {
    Json document;
    document["asset"] = {{"version", "2.0"}};
    if (!options_.generator.empty()) document["asset"]["generator"] = options_.generator;
    const std::vector<int> roots = scene_roots();
    if (!roots.empty()) {
      document["scene"] = 0;
      document["scenes"] = Json::array({{{"nodes", roots}}});
    }
    Json nodes = encode_nodes();
    Json meshes = Json::array();
    for (const Mesh& mesh : avatar_.meshes) meshes.push_back(encode_mesh(mesh));
    Json skins = Json::array();
    for (std::size_t s = 0; s < avatar_.skins.size(); ++s) skins.push_back(encode_skin(s));
    Json materials = Json::array();
    for (std::size_t m = 0; m < avatar_.materials.size(); ++m)
      materials.push_back(encode_material(m));
    Json textures = Json::array(), images = Json::array();
    for (std::size_t t = 0; t < avatar_.textures.size(); ++t) {
      images.push_back(encode_image(t));
      textures.push_back({{"sampler", 0}, {"source", t}});
    }
    // glTF forbids empty top-level arrays: each is written only when it has an entry.
    const auto put = [&document](const char* key, Json& array) {
      if (!array.empty()) document[key] = std::move(array);
    };
    put("nodes", nodes);
    put("meshes", meshes);
    put("skins", skins);
    put("materials", materials);
    put("textures", textures);
    put("images", images);
    if (!avatar_.textures.empty())
      document["samplers"] = Json::array({{{"magFilter", kLinear},
                                           {"minFilter", kLinearMipmapLinear},
                                           {"wrapS", kRepeat},
                                           {"wrapT", kRepeat}}});
    put("accessors", accessors_);
    put("bufferViews", views_);
    bin_.resize(padded4(bin_.size()), 0);
    if (!bin_.empty()) document["buffers"] = Json::array({{{"byteLength", bin_.size()}}});
    return build_glb(document.dump(), bin_);
  }

 private:
  // ---- buffer ---------------------------------------------------------------------------------

  // Appends `bytes` at the next 4-byte boundary as a new bufferView; returns its index.
  int add_view(std::span<const std::uint8_t> bytes, int target) {
    bin_.resize(padded4(bin_.size()), 0);
    Json view = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes.size()}};
    if (target != kNoTarget) view["target"] = target;
    bin_.insert(bin_.end(), bytes.begin(), bytes.end());
    views_.push_back(std::move(view));
    return static_cast<int>(views_.size() - 1);
  }
  int add_view(const std::vector<float>& values, int target) {
    return add_view(
        {reinterpret_cast<const std::uint8_t*>(values.data()), values.size() * sizeof(float)},
        target);
  }

  int add_accessor(Json accessor) {
    accessors_.push_back(std::move(accessor));
    return static_cast<int>(accessors_.size() - 1);
  }

  // Per-component min and max over `values` (`components` per element), which glTF requires on
  // POSITION accessors, morph targets' included.
  static void add_bounds(Json& accessor, std::span<const float> values, std::size_t components) {
    std::vector<float> low(components, std::numeric_limits<float>::infinity());
    std::vector<float> high(components, -std::numeric_limits<float>::infinity());
    for (std::size_t i = 0; i < values.size(); ++i) {
      low[i % components] = std::min(low[i % components], values[i]);
      high[i % components] = std::max(high[i % components], values[i]);
    }
    accessor["min"] = low;
    accessor["max"] = high;
  }

  int add_floats(const std::vector<float>& values, std::size_t components, const char* type,
                 int target, bool bounds = false) {
    Json accessor = {{"bufferView", add_view(values, target)},
                     {"componentType", kFloat},
                     {"count", values.size() / components},
                     {"type", type}};
    if (bounds) add_bounds(accessor, values, components);
    return add_accessor(std::move(accessor));
  }

  // A morph target attribute: dense, or (with sparse targets on, when smaller) a sparse accessor
  // over implicit zeros, without a bufferView, that lists only the vertices that move; one that
  // is zero everywhere then stores no data at all. The bounds cover the final values, zeros
  // included.
  int add_deltas(const std::vector<Vec3>& deltas, bool bounds) {
    const std::vector<float> flat = flatten(deltas);
    const std::size_t n = deltas.size();
    std::vector<std::uint32_t> moving;
    for (std::size_t i = 0; i < n; ++i)
      if (deltas[i] != Vec3::Zero()) moving.push_back(static_cast<std::uint32_t>(i));
    const std::size_t index_width = n <= 256 ? 1 : n <= 65536 ? 2 : 4;
    const std::size_t sparse_bytes =
        padded4(moving.size() * index_width) + moving.size() * sizeof(Vec3);
    const bool sparse = options_.sparse_targets && sparse_bytes < n * sizeof(Vec3);
    Json accessor = Json::object();
    if (!sparse) accessor["bufferView"] = add_view(flat, kArrayBuffer);
    accessor["componentType"] = kFloat;
    accessor["count"] = n;
    accessor["type"] = "VEC3";
    if (bounds) add_bounds(accessor, flat, 3);
    if (sparse && !moving.empty()) {
      std::vector<float> values;
      values.reserve(moving.size() * 3);
      for (auto i : moving) values.insert(values.end(), deltas[i].data(), deltas[i].data() + 3);
      const int index_type = index_width == 1   ? kUnsignedByte
                             : index_width == 2 ? kUnsignedShort
                                                : kUnsignedInt;
      accessor["sparse"] = {
          {"count", moving.size()},
          {"indices",
           {{"bufferView", add_view(pack_unsigned(moving, index_width), kNoTarget)},
            {"componentType", index_type}}},
          {"values", {{"bufferView", add_view(values, kNoTarget)}}}};
    }
    return add_accessor(std::move(accessor));
  }

  // ---- nodes ----------------------------------------------------------------------------------

  std::string node_what(std::size_t i) const {
    return fmt::format("{}: node {} ('{}')", where_, i, avatar_.nodes[i].name);
  }

  // Avatar::scene_roots, or every root node when the avatar lists none.
  std::vector<int> scene_roots() const {
    std::vector<int> roots = avatar_.scene_roots;
    if (roots.empty())
      for (std::size_t i = 0; i < avatar_.nodes.size(); ++i)
        if (avatar_.nodes[i].parent < 0) roots.push_back(static_cast<int>(i));
    for (int root : roots) {
      if (root < 0 || u(root) >= avatar_.nodes.size())
        fail("{}: scene root {} is not one of the {} nodes", where_, root, avatar_.nodes.size());
      if (avatar_.nodes[u(root)].parent >= 0)
        fail("{}: scene root node {} ('{}') has a parent; a glTF scene lists root nodes", where_,
             root, avatar_.nodes[u(root)].name);
    }
    return roots;
  }

  Json encode_nodes() const {
    const auto& nodes = avatar_.nodes;
    // A glTF node names the mesh it places; the avatar keeps that as Mesh::node.
    std::vector<int> mesh_of_node(nodes.size(), -1);
    for (std::size_t m = 0; m < avatar_.meshes.size(); ++m) {
      const Mesh& mesh = avatar_.meshes[m];
      if (mesh.node < 0 || u(mesh.node) >= nodes.size())
        fail("{}: mesh '{}': its node {} is not one of the {} nodes", where_, mesh.name, mesh.node,
             nodes.size());
      int& placed = mesh_of_node[u(mesh.node)];
      if (placed >= 0)
        fail("{}: meshes '{}' and '{}' are both on node {}; a glTF node places one mesh", where_,
             avatar_.meshes[u(placed)].name, mesh.name, mesh.node);
      placed = static_cast<int>(m);
    }
    Json out = Json::array();
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const Node& node = nodes[i];
      check_finite(node.translation, node_what(i), "translation");
      check_finite(node.rotation.coeffs(), node_what(i), "rotation");
      check_finite(node.scale, node_what(i), "scale");
      if (node.rotation.squaredNorm() == 0.0f)
        fail("{}: rotation is a zero quaternion", node_what(i));
      Json json = Json::object();
      if (!node.name.empty()) json["name"] = node.name;
      const Quat rotation = node.rotation.normalized();
      if (node.translation != Vec3::Zero())
        json["translation"] = {node.translation.x(), node.translation.y(), node.translation.z()};
      if (rotation.vec() != Vec3::Zero())  // glTF order x, y, z, w
        json["rotation"] = {rotation.x(), rotation.y(), rotation.z(), rotation.w()};
      if (node.scale != Vec3::Ones())
        json["scale"] = {node.scale.x(), node.scale.y(), node.scale.z()};
      for (int child : node.children) {
        if (child < 0 || u(child) >= nodes.size())
          fail("{}: child {} is not one of the {} nodes", node_what(i), child, nodes.size());
        if (nodes[u(child)].parent != static_cast<int>(i) ||
            std::count(node.children.begin(), node.children.end(), child) != 1)
          fail("{}: lists child {}, whose parent is {}", node_what(i), child,
               nodes[u(child)].parent);
      }
      if (!node.children.empty()) json["children"] = node.children;
      if (const int m = mesh_of_node[i]; m >= 0) {
        json["mesh"] = m;
        if (avatar_.meshes[u(m)].skin >= 0) json["skin"] = avatar_.meshes[u(m)].skin;
      }
      out.push_back(std::move(json));
    }
    // Every parent lists its child (checked above the other way round), and no chain of parents
    // loops.
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const int parent = nodes[i].parent;
      if (parent < 0) continue;
      if (u(parent) >= nodes.size())
        fail("{}: parent {} is not one of the {} nodes", node_what(i), parent, nodes.size());
      const auto& siblings = nodes[u(parent)].children;
      if (std::find(siblings.begin(), siblings.end(), static_cast<int>(i)) == siblings.end())
        fail("{}: its parent {} does not list it as a child", node_what(i), parent);
      int at = static_cast<int>(i);
      for (std::size_t steps = 0; at >= 0; ++steps, at = nodes[u(at)].parent)
        if (steps > nodes.size()) fail("{}: its chain of parents loops", node_what(i));
    }
    return out;
  }

  // ---- meshes ---------------------------------------------------------------------------------

  Json encode_mesh(const Mesh& mesh) {
    const auto what = fmt::format("{}: mesh '{}'", where_, mesh.name);
    const std::size_t targets = mesh.target_names.size();
    if (mesh.primitives.empty()) fail("{}: has no primitives", what);
    if (mesh.skin >= 0 && u(mesh.skin) >= avatar_.skins.size())
      fail("{}: skin {} does not exist ({} skins)", what, mesh.skin, avatar_.skins.size());
    if (!mesh.default_weights.empty() && mesh.default_weights.size() != targets)
      fail("{}: {} default weights for {} morph targets", what, mesh.default_weights.size(),
           targets);
    check_finite(mesh.default_weights, what, "default weights");
    Json primitives = Json::array();
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p)
      primitives.push_back(encode_primitive(mesh, p));
    Json out = Json::object();
    if (!mesh.name.empty()) out["name"] = mesh.name;
    out["primitives"] = std::move(primitives);
    if (targets > 0) {
      out["weights"] =
          mesh.default_weights.empty() ? std::vector<float>(targets, 0.0f) : mesh.default_weights;
      out["extras"] = {{"targetNames", mesh.target_names}};  // where three.js reads them
    }
    return out;
  }

  Json encode_primitive(const Mesh& mesh, std::size_t p) {
    const Primitive& prim = mesh.primitives[p];
    const auto what = fmt::format("{}: mesh '{}' primitive {}", where_, mesh.name, p);
    const std::size_t n = prim.positions.size();
    if (n == 0) fail("{}: has no vertices", what);
    const auto check_count = [&](std::size_t count, const char* attribute) {
      if (count != 0 && count != n)
        fail("{}: {} has {} values for {} vertices", what, attribute, count, n);
    };
    check_count(prim.normals.size(), "NORMAL");
    check_count(prim.uvs.size(), "TEXCOORD_0");
    check_count(prim.joints.size(), "JOINTS_0");
    check_count(prim.weights.size(), "WEIGHTS_0");
    if (prim.joints.empty() != prim.weights.empty())
      fail("{}: has JOINTS_0 or WEIGHTS_0 without the other", what);

    Json attributes = Json::object();
    const std::vector<float> positions = flatten(prim.positions);
    check_finite(positions, what, "POSITION");
    attributes["POSITION"] = add_floats(positions, 3, "VEC3", kArrayBuffer, true);
    if (!prim.normals.empty()) {
      std::vector<Vec3> normals = prim.normals;
      for (std::size_t i = 0; i < n; ++i) {
        if (!normals[i].allFinite() || normals[i].squaredNorm() == 0.0f)
          fail("{}: NORMAL of vertex {} is zero or not finite", what, i);
        normals[i].normalize();
      }
      attributes["NORMAL"] = add_floats(flatten(normals), 3, "VEC3", kArrayBuffer);
    }
    if (!prim.uvs.empty()) {
      const std::vector<float> uvs = flatten(prim.uvs);
      check_finite(uvs, what, "TEXCOORD_0");
      attributes["TEXCOORD_0"] = add_floats(uvs, 2, "VEC2", kArrayBuffer);
    }
    if (mesh.skin >= 0 && prim.joints.empty())
      fail("{}: has no JOINTS_0/WEIGHTS_0, but its mesh has skin {}", what, mesh.skin);
    if (!prim.joints.empty()) add_skinning(mesh, prim, what, attributes);

    Json out = {{"attributes", std::move(attributes)}, {"indices", add_indices(prim, what)}};
    if (prim.material >= 0) {
      if (u(prim.material) >= avatar_.materials.size())
        fail("{}: material {} does not exist ({} materials)", what, prim.material,
             avatar_.materials.size());
      const Material& material = avatar_.materials[u(prim.material)];
      if ((material.base_color_texture >= 0 || material.normal_texture >= 0) && prim.uvs.empty())
        fail("{}: material '{}' has a texture, but the primitive has no TEXCOORD_0", what,
             material.name);
      out["material"] = prim.material;
    }
    if (prim.targets.size() != mesh.target_names.size())
      fail("{}: has {} morph targets, the mesh names {}", what, prim.targets.size(),
           mesh.target_names.size());
    if (!prim.targets.empty()) out["targets"] = encode_targets(mesh, prim, what);
    return out;
  }

  // JOINTS_0 and WEIGHTS_0 as the validator wants them: every row of weights sums to 1 (it is
  // renormalised), a joint listed twice in a row becomes one influence, and an influence of zero
  // weight points at joint 0.
  void add_skinning(const Mesh& mesh, const Primitive& prim, const std::string& what,
                    Json& attributes) {
    const std::size_t joint_count = mesh.skin >= 0 ? avatar_.skins[u(mesh.skin)].joints.size()
                                                   : std::numeric_limits<std::uint16_t>::max() + 1u;
    const std::size_t n = prim.positions.size();
    std::vector<std::uint32_t> joints(n * u(kInfluences));
    std::vector<float> weights(n * u(kInfluences));
    std::uint32_t max_joint = 0;
    for (std::size_t v = 0; v < n; ++v) {
      std::array<std::uint16_t, kInfluences> joint = prim.joints[v];
      Vec4 weight = prim.weights[v];
      for (int c = 0; c < kInfluences; ++c) {
        if (!std::isfinite(weight[c]) || weight[c] < 0.0f)
          fail("{}: WEIGHTS_0 of vertex {} is negative or not finite ({})", what, v, weight[c]);
        if (weight[c] > 0.0f && joint[u(c)] >= joint_count)
          fail("{}: JOINTS_0 value {} of vertex {} is beyond the skin's {} joints", what,
               joint[u(c)], v, joint_count);
      }
      for (int c = 1; c < kInfluences; ++c)
        for (int d = 0; d < c; ++d)
          if (weight[c] > 0.0f && weight[d] > 0.0f && joint[u(c)] == joint[u(d)]) {
            weight[d] += weight[c];
            weight[c] = 0.0f;
          }
      const float sum = weight.sum();
      if (sum <= 0.0f) fail("{}: WEIGHTS_0 of vertex {} are all zero", what, v);
      weight /= sum;
      for (int c = 0; c < kInfluences; ++c) {
        const std::uint32_t index = weight[c] > 0.0f ? joint[u(c)] : 0u;
        joints[v * u(kInfluences) + u(c)] = index;
        weights[v * u(kInfluences) + u(c)] = weight[c];
        max_joint = std::max(max_joint, index);
      }
    }
    const bool bytes = max_joint < kByteJoints;
    attributes["JOINTS_0"] =
        add_accessor({{"bufferView", add_view(pack_unsigned(joints, bytes ? 1 : 2), kArrayBuffer)},
                      {"componentType", bytes ? kUnsignedByte : kUnsignedShort},
                      {"count", n},
                      {"type", "VEC4"}});
    attributes["WEIGHTS_0"] = add_floats(weights, u(kInfluences), "VEC4", kArrayBuffer);
  }

  int add_indices(const Primitive& prim, const std::string& what) {
    const std::size_t n = prim.positions.size();
    if (prim.indices.empty()) fail("{}: has no triangles", what);
    if (prim.indices.size() % 3 != 0)
      fail("{}: {} indices is not a whole number of triangles", what, prim.indices.size());
    for (std::size_t i = 0; i < prim.indices.size(); ++i)
      if (prim.indices[i] >= n)
        fail("{}: index {} (at {}) is beyond its {} vertices", what, prim.indices[i], i, n);
    const bool shorts = n < kShortIndexVertices;
    return add_accessor(
        {{"bufferView", add_view(pack_unsigned(prim.indices, shorts ? 2 : 4), kElementArrayBuffer)},
         {"componentType", shorts ? kUnsignedShort : kUnsignedInt},
         {"count", prim.indices.size()},
         {"type", "SCALAR"}});
  }

  // When any target of the primitive moves normals, every target gets a NORMAL (zero where it
  // has none): three.js otherwise takes the base normals as that target's deltas.
  Json encode_targets(const Mesh& mesh, const Primitive& prim, const std::string& what) {
    const std::size_t n = prim.positions.size();
    bool any_normals = false;
    for (std::size_t t = 0; t < prim.targets.size(); ++t) {
      const MorphTarget& target = prim.targets[t];
      const auto twhat = fmt::format("{}: target {} ('{}')", what, t, mesh.target_names[t]);
      if (target.position_deltas.size() != n)
        fail("{}: {} position deltas for {} vertices", twhat, target.position_deltas.size(), n);
      if (!target.normal_deltas.empty() && target.normal_deltas.size() != n)
        fail("{}: {} normal deltas for {} vertices", twhat, target.normal_deltas.size(), n);
      if (!target.normal_deltas.empty() && prim.normals.empty())
        fail("{}: has normal deltas, but the primitive has no NORMAL", twhat);
      check_finite(flatten(target.position_deltas), twhat, "POSITION deltas");
      check_finite(flatten(target.normal_deltas), twhat, "NORMAL deltas");
      any_normals = any_normals || !target.normal_deltas.empty();
    }
    const std::vector<Vec3> no_normals(any_normals ? n : 0, Vec3::Zero());
    Json out = Json::array();
    for (const MorphTarget& target : prim.targets) {
      Json attributes = {{"POSITION", add_deltas(target.position_deltas, true)}};
      if (any_normals)
        attributes["NORMAL"] =
            add_deltas(target.normal_deltas.empty() ? no_normals : target.normal_deltas, false);
      out.push_back(std::move(attributes));
    }
    return out;
  }

  // ---- skins, materials, images ---------------------------------------------------------------

  Json encode_skin(std::size_t s) {
    const Skin& skin = avatar_.skins[s];
    const auto what = fmt::format("{}: skin {} ('{}')", where_, s, skin.name);
    if (skin.joints.empty()) fail("{}: has no joints", what);
    for (int joint : skin.joints)
      if (joint < 0 || u(joint) >= avatar_.nodes.size())
        fail("{}: joint node {} is not one of the {} nodes", what, joint, avatar_.nodes.size());
    if (skin.skeleton >= 0 && u(skin.skeleton) >= avatar_.nodes.size())
      fail("{}: skeleton node {} is not one of the {} nodes", what, skin.skeleton,
           avatar_.nodes.size());
    Json out = Json::object();
    if (!skin.name.empty()) out["name"] = skin.name;
    if (!skin.inverse_bind_matrices.empty()) {  // without them glTF takes identities
      if (skin.inverse_bind_matrices.size() != skin.joints.size())
        fail("{}: {} inverse bind matrices for {} joints", what, skin.inverse_bind_matrices.size(),
             skin.joints.size());
      std::vector<float> matrices;
      matrices.reserve(skin.joints.size() * 16);
      for (const Mat4& m : skin.inverse_bind_matrices)  // column-major, as glTF
        matrices.insert(matrices.end(), m.data(), m.data() + 16);
      check_finite(matrices, what, "inverse bind matrices");
      out["inverseBindMatrices"] = add_floats(matrices, 16, "MAT4", kNoTarget);
    }
    if (skin.skeleton >= 0) out["skeleton"] = skin.skeleton;
    out["joints"] = skin.joints;
    return out;
  }

  Json encode_material(std::size_t m) {
    const Material& material = avatar_.materials[m];
    const auto what = fmt::format("{}: material {} ('{}')", where_, m, material.name);
    for (int c = 0; c < 4; ++c)
      check_unit_range(material.base_color_factor[c], what, "baseColorFactor");
    check_unit_range(material.metallic_factor, what, "metallicFactor");
    check_unit_range(material.roughness_factor, what, "roughnessFactor");
    if (!(material.alpha_cutoff >= 0.0f) || !std::isfinite(material.alpha_cutoff))
      fail("{}: alphaCutoff = {} is negative or not finite", what, material.alpha_cutoff);
    for (int texture : {material.base_color_texture, material.normal_texture})
      if (texture >= 0 && u(texture) >= avatar_.textures.size())
        fail("{}: texture {} does not exist ({} textures)", what, texture, avatar_.textures.size());
    if (material.base_color_texture >= 0 && material.base_color_uv_set != 0)
      fail("{}: the base colour texture reads TEXCOORD_{}; an avatar keeps TEXCOORD_0 only", what,
           material.base_color_uv_set);

    Json pbr = Json::object();
    if (material.base_color_factor != Vec4::Ones()) {
      const Vec4& f = material.base_color_factor;
      pbr["baseColorFactor"] = {f.x(), f.y(), f.z(), f.w()};
    }
    if (material.base_color_texture >= 0)
      pbr["baseColorTexture"] = {{"index", material.base_color_texture},
                                 {"texCoord", material.base_color_uv_set}};
    if (material.metallic_factor != 1.0f) pbr["metallicFactor"] = material.metallic_factor;
    if (material.roughness_factor != 1.0f) pbr["roughnessFactor"] = material.roughness_factor;
    Json out = Json::object();
    if (!material.name.empty()) out["name"] = material.name;
    if (!pbr.empty()) out["pbrMetallicRoughness"] = std::move(pbr);
    if (material.normal_texture >= 0) out["normalTexture"] = {{"index", material.normal_texture}};
    if (material.alpha_mode == AlphaMode::mask) {
      out["alphaMode"] = "MASK";
      out["alphaCutoff"] = material.alpha_cutoff;  // the validator warns about it in other modes
    } else if (material.alpha_mode == AlphaMode::blend) {
      out["alphaMode"] = "BLEND";
    }
    if (material.double_sided) out["doubleSided"] = true;
    return out;
  }

  // The texture's RGBA8 pixels as a PNG in the buffer, whatever format it was read from.
  Json encode_image(std::size_t t) {
    const Texture& texture = avatar_.textures[t];
    const auto what = fmt::format("{}: texture {} ('{}')", where_, t, texture.name);
    const auto pixels = static_cast<std::size_t>(std::max(texture.width, 0)) *
                        static_cast<std::size_t>(std::max(texture.height, 0));
    if (pixels == 0 || texture.rgba.size() != pixels * 4)
      fail(
          "{}: {} bytes of pixels for {}x{} RGBA8 (textures loaded with decode_textures = false "
          "have none)",
          what, texture.rgba.size(), texture.width, texture.height);
    // An opaque texture is written as RGB, a quarter less to compress; the loader reads it back
    // as RGBA with alpha 255, the same pixels.
    bool opaque = true;
    for (std::size_t p = 0; p < pixels && opaque; ++p) opaque = texture.rgba[p * 4 + 3] == 255;
    std::vector<std::uint8_t> rgb;
    if (opaque) {
      rgb.reserve(pixels * 3);
      for (std::size_t p = 0; p < pixels; ++p)
        rgb.insert(rgb.end(), texture.rgba.begin() + static_cast<std::ptrdiff_t>(p * 4),
                   texture.rgba.begin() + static_cast<std::ptrdiff_t>(p * 4 + 3));
    }
    const int channels = opaque ? 3 : 4;
    std::vector<std::uint8_t> png;
    if (!stbi_write_png_to_func(append_bytes, &png, texture.width, texture.height, channels,
                                opaque ? rgb.data() : texture.rgba.data(),
                                texture.width * channels))
      fail("{}: PNG encoding failed", what);
    Json out = Json::object();
    if (!texture.name.empty()) out["name"] = texture.name;
    out["bufferView"] = add_view(png, kNoTarget);
    out["mimeType"] = "image/png";
    return out;
  }

  const Avatar& avatar_;
  const GlbWriteOptions& options_;
  const std::string where_;
  std::vector<std::uint8_t> bin_;
  Json views_ = Json::array();
  Json accessors_ = Json::array();
};

}  // namespace

std::vector<std::uint8_t> avatar_glb_bytes(const Avatar& avatar, const GlbWriteOptions& options) {
  return Encoder(avatar, options, avatar.source.empty() ? "avatar" : avatar.source).encode();
}

void write_avatar_glb(const Avatar& avatar, const std::filesystem::path& path,
                      const GlbWriteOptions& options) {
  const std::vector<std::uint8_t> glb = Encoder(avatar, options, path.string()).encode();
  write_text_file(path, {reinterpret_cast<const char*>(glb.data()), glb.size()});
}

}  // namespace orate::avatar
