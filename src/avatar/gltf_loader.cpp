// glTF 2.0 / GLB reading: the container and extensions are handled here, tinygltf parses the
// document, and everything is copied into orate's own types (avatar.hpp).
//
// Why the container is parsed by hand before tinygltf sees it: EXT_meshopt_compression files carry
// "fallback" buffers with no data (byteLength is the decoded size). tinygltf 2.7 would try to fill
// them from the BIN chunk and fail, so they are replaced by a one-byte data URI, and the decoded
// bufferViews are written into a buffer of the real size after parsing.
#include <meshoptimizer.h>
#include <tiny_gltf.h>
#include <webp/decode.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "gltf_internal.hpp"
#include "orate/avatar/avatar.hpp"
#include "orate/core/error.hpp"
#include "orate/core/log.hpp"

namespace orate::avatar {
namespace {

using json = nlohmann::json;

constexpr std::size_t kMaxFileBytes = std::size_t{2} << 30;

constexpr std::string_view kMeshopt = "EXT_meshopt_compression";
constexpr std::string_view kWebp = "EXT_texture_webp";

// Extensions whose meaning this loader implements; any other listed in extensionsRequired is
// refused, since the file cannot be shown correctly without it.
constexpr std::array<std::string_view, 3> kSupportedRequired = {"KHR_mesh_quantization", kMeshopt,
                                                                 kWebp};

struct Container {
  json document;
  std::span<const std::uint8_t> bin;  // empty for .gltf or a GLB without BIN chunk
  bool binary = false;
};

Container parse_container(std::span<const std::uint8_t> bytes, const std::string& name) {
  const GltfParts parts = split_gltf(bytes, name);
  Container container;
  container.bin = parts.bin;
  container.binary = parts.binary;
  try {
    container.document = json::parse(parts.json);
  } catch (const json::exception& e) {
    fail("{}: invalid glTF JSON: {}", name, e.what());
  }
  if (!container.document.is_object()) fail("{}: glTF JSON is not an object", name);
  return container;
}

std::vector<std::string> string_list(const json& document, const char* key) {
  std::vector<std::string> out;
  if (auto it = document.find(key); it != document.end() && it->is_array())
    for (const auto& v : *it)
      if (v.is_string()) out.push_back(v.get<std::string>());
  return out;
}

const json* find_path(const json& object, std::initializer_list<const char*> keys) {
  const json* at = &object;
  for (const char* key : keys) {
    if (!at->is_object()) return nullptr;
    auto it = at->find(key);
    if (it == at->end()) return nullptr;
    at = &*it;
  }
  return at;
}

// Replaces empty meshopt fallback buffers with a one-byte data URI; returns the real byte lengths.
std::map<int, std::size_t> patch_meshopt_fallbacks(json& document) {
  std::map<int, std::size_t> real_lengths;
  auto buffers = document.find("buffers");
  if (buffers == document.end() || !buffers->is_array()) return real_lengths;
  for (std::size_t i = 0; i < buffers->size(); ++i) {
    auto& buffer = (*buffers)[i];
    const json* fallback = find_path(buffer, {"extensions", kMeshopt.data(), "fallback"});
    if (!fallback || !fallback->is_boolean() || !fallback->get<bool>()) continue;
    if (buffer.contains("uri")) continue;  // has real (if unused) data: tinygltf can read it
    real_lengths[static_cast<int>(i)] = buffer.value("byteLength", std::size_t{0});
    buffer["uri"] = "data:application/octet-stream;base64,AA==";
    buffer["byteLength"] = 1;
  }
  return real_lengths;
}

// ---- images ---------------------------------------------------------------------------------

struct ImageContext {
  bool decode = true;
  std::map<int, std::string> failures;  // image index -> reason
};

bool is_webp(const unsigned char* bytes, int size) {
  return size >= 12 && std::memcmp(bytes, "RIFF", 4) == 0 && std::memcmp(bytes + 8, "WEBP", 4) == 0;
}

// tinygltf's image callback. PNG and JPEG go to tinygltf's own decoder (stb_image, compiled into
// libtinygltf), which returns RGBA8 (or 16 bit, reduced later); WebP goes to libwebp. A failure is
// recorded and reported after parsing with the image's name, rather than as tinygltf's error text.
bool load_image(tinygltf::Image* image, const int image_index, std::string* err, std::string* warn,
                int, int, const unsigned char* bytes, int size, void* user_data) {
  auto& context = *static_cast<ImageContext*>(user_data);
  if (is_webp(bytes, size)) {
    if (image->mimeType.empty()) image->mimeType = "image/webp";
    int width = 0, height = 0;
    if (!WebPGetInfo(bytes, static_cast<std::size_t>(size), &width, &height)) {
      context.failures[image_index] = "invalid WebP data";
      return true;
    }
    image->width = width;
    image->height = height;
    image->component = 4;
    image->bits = 8;
    image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    if (!context.decode) return true;
    std::uint8_t* rgba = WebPDecodeRGBA(bytes, static_cast<std::size_t>(size), &width, &height);
    if (!rgba) {
      context.failures[image_index] = "libwebp cannot decode it";
      return true;
    }
    image->image.assign(rgba, rgba + static_cast<std::size_t>(width) * height * 4);
    WebPFree(rgba);
    return true;
  }
  if (!context.decode) return true;
  std::string reason;
  if (!tinygltf::LoadImageData(image, image_index, &reason, warn, 0, 0, bytes, size, nullptr)) {
    auto line = reason.substr(0, reason.find('\n'));
    context.failures[image_index] = line.empty() ? "stb_image cannot decode it" : line;
    image->image.clear();
  }
  (void)err;
  return true;
}

Texture convert_image(const tinygltf::Image& image, const std::string& name) {
  Texture texture;
  texture.name = image.name;
  texture.mime_type = image.mimeType;
  texture.width = image.width;
  texture.height = image.height;
  if (image.image.empty()) return texture;
  std::size_t pixels = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  int components = image.component;
  std::size_t bytes_per_channel = image.bits == 16 ? 2 : 1;
  if (components < 1 || components > 4 ||
      image.image.size() < pixels * static_cast<std::size_t>(components) * bytes_per_channel)
    fail("{}: image '{}': decoder returned {} bytes for {}x{}x{}", name, image.name,
         image.image.size(), image.width, image.height, components);
  texture.rgba.resize(pixels * 4);
  for (std::size_t p = 0; p < pixels; ++p) {
    std::array<std::uint8_t, 4> px = {0, 0, 0, 255};
    for (int c = 0; c < components; ++c) {
      std::size_t at = (p * static_cast<std::size_t>(components) + static_cast<std::size_t>(c)) *
                       bytes_per_channel;
      // 16-bit channels keep their high byte (little-endian storage).
      px[static_cast<std::size_t>(c)] = bytes_per_channel == 2 ? image.image[at + 1] : image.image[at];
    }
    if (components == 1 || components == 2) {  // grey (+ alpha)
      std::uint8_t alpha = components == 2 ? px[1] : std::uint8_t{255};
      px = {px[0], px[0], px[0], alpha};
    }
    std::memcpy(texture.rgba.data() + p * 4, px.data(), 4);
  }
  return texture;
}

// ---- meshopt --------------------------------------------------------------------------------

void decode_meshopt_views(const json& document, tinygltf::Model& model,
                          const std::map<int, std::size_t>& real_lengths, const std::string& name) {
  for (const auto& [buffer, length] : real_lengths)
    model.buffers[static_cast<std::size_t>(buffer)].data.assign(length, 0);
  auto views = document.find("bufferViews");
  if (views == document.end() || !views->is_array()) return;
  for (std::size_t v = 0; v < views->size(); ++v) {
    const json* ext = find_path((*views)[v], {"extensions", kMeshopt.data()});
    if (!ext) continue;
    auto where = fmt::format("{}: bufferView {} ({})", name, v, kMeshopt);
    std::size_t source = ext->value("buffer", std::size_t{0});
    std::size_t offset = ext->value("byteOffset", std::size_t{0});
    std::size_t length = ext->value("byteLength", std::size_t{0});
    std::size_t stride = ext->value("byteStride", std::size_t{0});
    std::size_t count = ext->value("count", std::size_t{0});
    std::string mode = ext->value("mode", std::string{});
    std::string filter = ext->value("filter", std::string{"NONE"});
    if (source >= model.buffers.size()) fail("{}: buffer {} does not exist", where, source);
    const auto& src = model.buffers[source].data;
    if (offset > src.size() || length > src.size() - offset)
      fail("{}: compressed range {}+{} is outside buffer {} ({} bytes)", where, offset, length,
           source, src.size());
    const auto& target_view = model.bufferViews[v];
    auto& dst = model.buffers[static_cast<std::size_t>(target_view.buffer)].data;
    if (stride == 0 || count * stride > target_view.byteLength ||
        target_view.byteOffset > dst.size() || count * stride > dst.size() - target_view.byteOffset)
      fail("{}: {} elements of {} bytes do not fit the view ({} bytes)", where, count, stride,
           target_view.byteLength);
    auto* out = dst.data() + target_view.byteOffset;
    const auto* in = src.data() + offset;
    int rc = 0;
    if (mode == "ATTRIBUTES") {
      rc = meshopt_decodeVertexBuffer(out, count, stride, in, length);
    } else if (mode == "TRIANGLES") {
      rc = meshopt_decodeIndexBuffer(out, count, stride, in, length);
    } else if (mode == "INDICES") {
      rc = meshopt_decodeIndexSequence(out, count, stride, in, length);
    } else {
      fail("{}: unknown mode '{}'", where, mode);
    }
    if (rc != 0) fail("{}: meshoptimizer cannot decode the data (code {})", where, rc);
    if (filter == "OCTAHEDRAL") {
      meshopt_decodeFilterOct(out, count, stride);
    } else if (filter == "QUATERNION") {
      meshopt_decodeFilterQuat(out, count, stride);
    } else if (filter == "EXPONENTIAL") {
      meshopt_decodeFilterExp(out, count, stride);
    } else if (filter != "NONE") {
      fail("{}: unknown filter '{}'", where, filter);
    }
  }
}

// ---- accessors ------------------------------------------------------------------------------

struct AccessorReader {
  const tinygltf::Model& model;
  const std::string& name;

  static double component(const std::uint8_t* at, int type, bool normalized) {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float f;
        std::memcpy(&f, at, 4);
        return f;
      }
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        double v = static_cast<std::int8_t>(*at);
        return normalized ? std::max(v / 127.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
        double v = *at;
        return normalized ? v / 255.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        std::int16_t s;
        std::memcpy(&s, at, 2);
        double v = s;
        return normalized ? std::max(v / 32767.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        std::uint16_t s;
        std::memcpy(&s, at, 2);
        double v = s;
        return normalized ? v / 65535.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        std::uint32_t u;
        std::memcpy(&u, at, 4);
        return u;
      }
      default:
        return 0.0;
    }
  }

  // Element `count` values of `components` components each, from a view (bounds checked).
  template <typename T>
  void read_strided(int view_index, std::size_t byte_offset, std::size_t count, int components,
                    int component_type, bool normalized, std::size_t explicit_stride,
                    const std::string& what, std::vector<T>& out, std::size_t out_stride,
                    const std::vector<std::uint32_t>* scatter) const {
    if (view_index < 0 || static_cast<std::size_t>(view_index) >= model.bufferViews.size())
      fail("{}: {}: bufferView {} does not exist", name, what, view_index);
    const auto& view = model.bufferViews[static_cast<std::size_t>(view_index)];
    if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model.buffers.size())
      fail("{}: {}: buffer {} does not exist", name, what, view.buffer);
    const auto& buffer = model.buffers[static_cast<std::size_t>(view.buffer)].data;
    if (view.byteOffset > buffer.size() || view.byteLength > buffer.size() - view.byteOffset)
      fail("{}: {}: bufferView {} ({}+{} bytes) is outside its buffer ({} bytes)", name, what,
           view_index, view.byteOffset, view.byteLength, buffer.size());
    int size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(component_type));
    if (size <= 0) fail("{}: {}: unknown component type {}", name, what, component_type);
    std::size_t element = static_cast<std::size_t>(size) * static_cast<std::size_t>(components);
    std::size_t stride = explicit_stride ? explicit_stride : element;
    if (count > 0 && (byte_offset > view.byteLength ||
                      (count - 1) * stride + element > view.byteLength - byte_offset))
      fail("{}: {}: {} elements at offset {} overrun bufferView {} ({} bytes)", name, what, count,
           byte_offset, view_index, view.byteLength);
    const std::uint8_t* base = buffer.data() + view.byteOffset + byte_offset;
    for (std::size_t i = 0; i < count; ++i) {
      std::size_t row = scatter ? (*scatter)[i] : i;
      for (int c = 0; c < components; ++c)
        out[row * out_stride + static_cast<std::size_t>(c)] = static_cast<T>(component(
            base + i * stride + static_cast<std::size_t>(c * size), component_type, normalized));
    }
  }

  const tinygltf::Accessor& accessor_at(int index, const std::string& what) const {
    if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size())
      fail("{}: {}: accessor {} does not exist", name, what, index);
    return model.accessors[static_cast<std::size_t>(index)];
  }

  // Reads any accessor (count * components values), sparse substitution included.
  template <typename T>
  std::vector<T> values(int index, const std::string& what, int* components_out = nullptr,
                        std::size_t* count_out = nullptr) const {
    const auto& accessor = accessor_at(index, what);
    int components = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(accessor.type));
    if (components <= 0) fail("{}: {}: accessor {} has an unknown type", name, what, index);
    auto width = static_cast<std::size_t>(components);
    std::vector<T> out(accessor.count * width, T{});
    if (accessor.bufferView >= 0) {
      std::size_t stride = 0;
      if (static_cast<std::size_t>(accessor.bufferView) < model.bufferViews.size())
        stride = model.bufferViews[static_cast<std::size_t>(accessor.bufferView)].byteStride;
      read_strided(accessor.bufferView, accessor.byteOffset, accessor.count, components,
                   accessor.componentType, accessor.normalized, stride, what, out, width, nullptr);
    }
    if (accessor.sparse.isSparse && accessor.sparse.count > 0) {
      auto n = static_cast<std::size_t>(accessor.sparse.count);
      std::vector<std::uint32_t> rows(n);
      read_strided(accessor.sparse.indices.bufferView,
                   static_cast<std::size_t>(accessor.sparse.indices.byteOffset), n, 1,
                   accessor.sparse.indices.componentType, false, 0, what + " sparse indices",
                   rows, 1, nullptr);
      for (auto row : rows)
        if (row >= accessor.count)
          fail("{}: {}: sparse index {} is beyond the accessor's {} elements", name, what, row,
               accessor.count);
      read_strided(accessor.sparse.values.bufferView,
                   static_cast<std::size_t>(accessor.sparse.values.byteOffset), n, components,
                   accessor.componentType, accessor.normalized, 0, what + " sparse values", out,
                   width, &rows);
    }
    if (components_out) *components_out = components;
    if (count_out) *count_out = accessor.count;
    return out;
  }

  template <typename Vec>
  std::vector<Vec> vectors(int index, const std::string& what, std::size_t expected_count) const {
    int components = 0;
    std::size_t count = 0;
    auto flat = values<float>(index, what, &components, &count);
    constexpr int kWant = Vec::RowsAtCompileTime;
    if (components != kWant)
      fail("{}: {}: expected {} components, accessor {} has {}", name, what, kWant, index,
           components);
    if (expected_count && count != expected_count)
      fail("{}: {}: {} elements, the primitive has {} vertices", name, what, count, expected_count);
    std::vector<Vec> out(count);
    for (std::size_t i = 0; i < count; ++i)
      for (int c = 0; c < kWant; ++c) out[i][c] = flat[i * kWant + static_cast<std::size_t>(c)];
    return out;
  }
};

// ---- conversion -----------------------------------------------------------------------------

std::vector<std::string> target_names_for(const json& document, std::size_t mesh_index,
                                          std::size_t target_count) {
  std::vector<std::string> names;
  const json* meshes = find_path(document, {"meshes"});
  if (meshes && meshes->is_array() && mesh_index < meshes->size()) {
    const auto& mesh = (*meshes)[mesh_index];
    const json* list = find_path(mesh, {"extras", "targetNames"});
    if (!list) {
      if (const json* primitives = find_path(mesh, {"primitives"});
          primitives && primitives->is_array() && !primitives->empty())
        list = find_path((*primitives)[0], {"extras", "targetNames"});
    }
    if (list && list->is_array())
      for (const auto& v : *list) names.push_back(v.is_string() ? v.get<std::string>() : "");
  }
  names.resize(std::max(names.size(), target_count));
  names.resize(target_count);
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i].empty()) names[i] = fmt::format("target_{}", i);
  return names;
}

std::vector<std::uint32_t> triangles_from(std::vector<std::uint32_t> order, int mode,
                                          const std::string& what, const std::string& name) {
  if (mode == TINYGLTF_MODE_TRIANGLES || mode == -1) {
    if (order.size() % 3 != 0)
      fail("{}: {}: {} indices is not a whole number of triangles", name, what, order.size());
    return order;
  }
  std::vector<std::uint32_t> out;
  if (order.size() >= 3) {
    for (std::size_t i = 2; i < order.size(); ++i) {
      if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        bool even = (i % 2) == 0;
        out.insert(out.end(), {order[i - 2], even ? order[i - 1] : order[i],
                               even ? order[i] : order[i - 1]});
      } else {  // fan
        out.insert(out.end(), {order[0], order[i - 1], order[i]});
      }
    }
  }
  return out;
}

Primitive convert_primitive(const tinygltf::Primitive& source, const AccessorReader& reader,
                            const std::string& what, std::size_t material_count) {
  Primitive primitive;
  auto attribute = [&source](const char* key) {
    auto it = source.attributes.find(key);
    return it == source.attributes.end() ? -1 : it->second;
  };
  int position = attribute("POSITION");
  if (position < 0) fail("{}: {}: has no POSITION attribute", reader.name, what);
  primitive.positions = reader.vectors<Vec3>(position, what + " POSITION", 0);
  std::size_t n = primitive.positions.size();
  if (int a = attribute("NORMAL"); a >= 0) {
    primitive.normals = reader.vectors<Vec3>(a, what + " NORMAL", n);
    for (auto& normal : primitive.normals)
      if (normal.squaredNorm() > 0) normal.normalize();  // quantised normals are not unit length
  }
  if (int a = attribute("TEXCOORD_0"); a >= 0)
    primitive.uvs = reader.vectors<Vec2>(a, what + " TEXCOORD_0", n);
  int joints = attribute("JOINTS_0"), weights = attribute("WEIGHTS_0");
  if ((joints >= 0) != (weights >= 0))
    fail("{}: {}: has JOINTS_0 or WEIGHTS_0 without the other", reader.name, what);
  if (joints >= 0) {
    int components = 0;
    std::size_t count = 0;
    auto j = reader.values<std::uint16_t>(joints, what + " JOINTS_0", &components, &count);
    constexpr int kInfluences = 4;
    if (components != kInfluences || count != n)
      fail("{}: {}: JOINTS_0 needs {} VEC4 elements, has {} of {} components", reader.name, what,
           n, count, components);
    primitive.joints.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t c = 0; c < kInfluences; ++c) primitive.joints[i][c] = j[i * kInfluences + c];
    primitive.weights = reader.vectors<Vec4>(weights, what + " WEIGHTS_0", n);
  }
  std::vector<std::uint32_t> order;
  if (source.indices >= 0) {
    order = reader.values<std::uint32_t>(source.indices, what + " indices");
    for (auto index : order) {
      if (index >= n)
        fail("{}: {}: index {} is beyond its {} vertices", reader.name, what, index, n);
      }
  } else {
    order.resize(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  }
  primitive.indices = triangles_from(std::move(order), source.mode, what, reader.name);
  if (source.material >= 0) {
    if (static_cast<std::size_t>(source.material) >= material_count)
      fail("{}: {}: material {} does not exist", reader.name, what, source.material);
    primitive.material = source.material;
  }
  for (std::size_t t = 0; t < source.targets.size(); ++t) {
    MorphTarget target;
    auto twhat = fmt::format("{} target {}", what, t);
    const auto& attributes = source.targets[t];
    if (auto it = attributes.find("POSITION"); it != attributes.end())
      target.position_deltas = reader.vectors<Vec3>(it->second, twhat + " POSITION", n);
    else
      target.position_deltas.assign(n, Vec3::Zero());
    if (auto it = attributes.find("NORMAL"); it != attributes.end())
      target.normal_deltas = reader.vectors<Vec3>(it->second, twhat + " NORMAL", n);
    primitive.targets.push_back(std::move(target));
  }
  return primitive;
}

void set_node_transform(Node& node, const tinygltf::Node& source) {
  if (source.matrix.size() == 16) {
    Mat4 m;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        m(r, c) = static_cast<float>(source.matrix[static_cast<std::size_t>(c * 4 + r)]);
    node.translation = m.block<3, 1>(0, 3);
    Eigen::Matrix3f linear = m.block<3, 3>(0, 0);
    Vec3 scale(linear.col(0).norm(), linear.col(1).norm(), linear.col(2).norm());
    if (linear.determinant() < 0) scale.x() = -scale.x();
    for (int c = 0; c < 3; ++c)
      if (scale[c] != 0) linear.col(c) /= scale[c];
    node.scale = scale;
    node.rotation = Quat(linear).normalized();
    return;
  }
  if (source.translation.size() == 3)
    node.translation = Vec3(static_cast<float>(source.translation[0]),
                            static_cast<float>(source.translation[1]),
                            static_cast<float>(source.translation[2]));
  if (source.rotation.size() == 4)  // glTF order x, y, z, w
    node.rotation = Quat(static_cast<float>(source.rotation[3]), static_cast<float>(source.rotation[0]),
                         static_cast<float>(source.rotation[1]), static_cast<float>(source.rotation[2]))
                        .normalized();
  if (source.scale.size() == 3)
    node.scale = Vec3(static_cast<float>(source.scale[0]), static_cast<float>(source.scale[1]),
                      static_cast<float>(source.scale[2]));
}

int texture_image(const json& document, int texture_index, std::size_t image_count,
                  const std::string& name) {
  if (texture_index < 0) return -1;
  const json* textures = find_path(document, {"textures"});
  if (!textures || !textures->is_array() || static_cast<std::size_t>(texture_index) >= textures->size())
    fail("{}: texture {} does not exist", name, texture_index);
  const auto& texture = (*textures)[static_cast<std::size_t>(texture_index)];
  int source = -1;
  if (const json* webp = find_path(texture, {"extensions", kWebp.data(), "source"}))
    source = webp->get<int>();
  else if (auto it = texture.find("source"); it != texture.end() && it->is_number_integer())
    source = it->get<int>();
  if (source >= 0 && static_cast<std::size_t>(source) >= image_count)
    fail("{}: texture {}: image {} does not exist", name, texture_index, source);
  return source;
}

Material convert_material(const tinygltf::Material& source, const json& document,
                          std::size_t image_count, const std::string& name) {
  Material material;
  material.name = source.name;
  const auto& pbr = source.pbrMetallicRoughness;
  if (pbr.baseColorFactor.size() == 4)
    for (int c = 0; c < 4; ++c)
      material.base_color_factor[c] = static_cast<float>(pbr.baseColorFactor[static_cast<std::size_t>(c)]);
  material.base_color_texture = texture_image(document, pbr.baseColorTexture.index, image_count, name);
  material.base_color_uv_set = pbr.baseColorTexture.texCoord;
  material.normal_texture = texture_image(document, source.normalTexture.index, image_count, name);
  material.metallic_factor = static_cast<float>(pbr.metallicFactor);
  material.roughness_factor = static_cast<float>(pbr.roughnessFactor);
  if (source.alphaMode == "MASK") material.alpha_mode = AlphaMode::mask;
  if (source.alphaMode == "BLEND") material.alpha_mode = AlphaMode::blend;
  material.alpha_cutoff = static_cast<float>(source.alphaCutoff);
  material.double_sided = source.doubleSided;
  return material;
}

std::vector<std::uint8_t> read_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail("{}: no such file", path.string());
  if (std::filesystem::is_directory(path, ec)) fail("{}: is a folder, not a glTF file", path.string());
  auto size = std::filesystem::file_size(path, ec);
  if (ec) fail("{}: cannot read: {}", path.string(), ec.message());
  if (size > kMaxFileBytes) fail("{}: {} bytes is too large for an avatar", path.string(), size);
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("{}: cannot open file", path.string());
  std::vector<std::uint8_t> bytes(size);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  if (!in) fail("{}: cannot read file", path.string());
  return bytes;
}

}  // namespace

Avatar load_avatar_from_memory(std::span<const std::uint8_t> bytes, const std::string& name,
                               const std::filesystem::path& base_dir, const LoadOptions& options) {
  Container container = parse_container(bytes, name);
  json& document = container.document;

  Avatar avatar;
  avatar.source = name;
  avatar.extensions_used = string_list(document, "extensionsUsed");
  avatar.extensions_required = string_list(document, "extensionsRequired");
  for (const auto& required : avatar.extensions_required)
    if (std::find(kSupportedRequired.begin(), kSupportedRequired.end(), required) ==
        kSupportedRequired.end()) {
      std::string supported;
      for (auto s : kSupportedRequired) supported += (supported.empty() ? "" : ", ") + std::string(s);
      fail("{}: requires glTF extension {}, which orate does not support (supported: {})", name,
           required, supported);
    }
  if (const json* generator = find_path(document, {"asset", "generator"}); generator && generator->is_string())
    avatar.generator = generator->get<std::string>();

  auto real_lengths = patch_meshopt_fallbacks(document);

  tinygltf::TinyGLTF gltf;
  ImageContext images{options.decode_textures, {}};
  gltf.SetImageLoader(load_image, &images);
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  if (container.binary) {
    std::vector<std::uint8_t> glb;
    std::span<const std::uint8_t> glb_bytes = bytes;
    if (!real_lengths.empty()) {
      glb = build_glb(document.dump(), container.bin);
      glb_bytes = glb;
    }
    ok = gltf.LoadBinaryFromMemory(&model, &err, &warn, glb_bytes.data(),
                                   static_cast<unsigned int>(glb_bytes.size()), base_dir.string());
  } else {
    std::string text = real_lengths.empty()
                           ? std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size())
                           : document.dump();
    ok = gltf.LoadASCIIFromString(&model, &err, &warn, text.c_str(),
                                  static_cast<unsigned int>(text.size()), base_dir.string());
  }
  if (!ok) {
    auto line = err.substr(0, err.find('\n'));
    fail("{}: invalid glTF: {}", name, line.empty() ? "tinygltf could not parse it" : line);
  }
  if (!warn.empty()) log::debug("{}: tinygltf: {}", name, warn.substr(0, warn.find('\n')));
  if (!images.failures.empty()) {
    const auto& [index, reason] = *images.failures.begin();
    const auto& image = model.images[static_cast<std::size_t>(index)];
    fail("{}: image {} ('{}', {}) cannot be decoded: {}", name, index, image.name,
         image.mimeType.empty() ? "unknown type" : image.mimeType, reason);
  }
  decode_meshopt_views(document, model, real_lengths, name);

  for (const auto& image : model.images) avatar.textures.push_back(convert_image(image, name));
  for (const auto& material : model.materials)
    avatar.materials.push_back(convert_material(material, document, model.images.size(), name));

  // Nodes and their hierarchy.
  avatar.nodes.resize(model.nodes.size());
  for (std::size_t i = 0; i < model.nodes.size(); ++i) {
    const auto& source = model.nodes[i];
    auto& node = avatar.nodes[i];
    node.name = source.name;
    set_node_transform(node, source);
    for (int child : source.children) {
      if (child < 0 || static_cast<std::size_t>(child) >= model.nodes.size())
        fail("{}: node {}: child {} does not exist", name, i, child);
      if (avatar.nodes[static_cast<std::size_t>(child)].parent >= 0 || static_cast<std::size_t>(child) == i)
        fail("{}: node {} has more than one parent", name, child);
      avatar.nodes[static_cast<std::size_t>(child)].parent = static_cast<int>(i);
      node.children.push_back(child);
    }
  }
  // A cycle would leave every node of it with a parent; walking up from each node finds it.
  for (std::size_t i = 0; i < avatar.nodes.size(); ++i) {
    int at = static_cast<int>(i);
    for (std::size_t steps = 0; at >= 0; ++steps) {
      if (steps > avatar.nodes.size()) fail("{}: node hierarchy has a cycle at node {}", name, i);
      at = avatar.nodes[static_cast<std::size_t>(at)].parent;
    }
  }
  int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
  if (static_cast<std::size_t>(scene) < model.scenes.size()) {
    avatar.scene_roots = model.scenes[static_cast<std::size_t>(scene)].nodes;
  } else {
    for (std::size_t i = 0; i < avatar.nodes.size(); ++i)
      if (avatar.nodes[i].parent < 0) avatar.scene_roots.push_back(static_cast<int>(i));
  }

  AccessorReader reader{model, name};
  for (std::size_t s = 0; s < model.skins.size(); ++s) {
    const auto& source = model.skins[s];
    Skin skin;
    skin.name = source.name;
    skin.skeleton = source.skeleton;
    for (int joint : source.joints) {
      if (joint < 0 || static_cast<std::size_t>(joint) >= avatar.nodes.size())
        fail("{}: skin {}: joint node {} does not exist", name, s, joint);
      skin.joints.push_back(joint);
    }
    if (source.inverseBindMatrices >= 0) {
      auto what = fmt::format("skin {} inverseBindMatrices", s);
      int components = 0;
      std::size_t count = 0;
      auto values = reader.values<float>(source.inverseBindMatrices, what, &components, &count);
      constexpr int kMatrixFloats = 16;
      if (components != kMatrixFloats || count < skin.joints.size())
        fail("{}: {}: need {} MAT4 elements, accessor has {} of {} components", name, what,
             skin.joints.size(), count, components);
      for (std::size_t j = 0; j < skin.joints.size(); ++j)
        skin.inverse_bind_matrices.push_back(
            Eigen::Map<const Mat4>(values.data() + j * kMatrixFloats));  // column-major, as glTF
    } else {
      skin.inverse_bind_matrices.assign(skin.joints.size(), Mat4::Identity());
    }
    avatar.skins.push_back(std::move(skin));
  }

  std::vector<std::vector<int>> instances(model.meshes.size());  // glTF mesh -> avatar meshes
  for (std::size_t n = 0; n < model.nodes.size(); ++n) {
    const auto& source = model.nodes[n];
    if (source.mesh < 0) continue;
    if (static_cast<std::size_t>(source.mesh) >= model.meshes.size())
      fail("{}: node {}: mesh {} does not exist", name, n, source.mesh);
    const auto& gltf_mesh = model.meshes[static_cast<std::size_t>(source.mesh)];
    Mesh mesh;
    mesh.name = gltf_mesh.name.empty() ? source.name : gltf_mesh.name;
    mesh.node = static_cast<int>(n);
    if (source.skin >= 0) {
      if (static_cast<std::size_t>(source.skin) >= avatar.skins.size())
        fail("{}: node {}: skin {} does not exist", name, n, source.skin);
      mesh.skin = source.skin;
    }
    std::size_t target_count = 0;
    for (std::size_t p = 0; p < gltf_mesh.primitives.size(); ++p) {
      const auto& prim = gltf_mesh.primitives[p];
      auto what = fmt::format("mesh '{}' primitive {}", mesh.name, p);
      if (prim.mode >= 0 && prim.mode < TINYGLTF_MODE_TRIANGLES) {
        log::debug("{}: {}: points/lines skipped", name, what);
        continue;
      }
      if (!mesh.primitives.empty() && prim.targets.size() != target_count)
        fail("{}: {}: has {} morph targets, the mesh's first primitive {}", name, what,
             prim.targets.size(), target_count);
      target_count = prim.targets.size();
      auto primitive = convert_primitive(prim, reader, what, avatar.materials.size());
      if (!primitive.joints.empty() && mesh.skin >= 0) {
        auto joint_count = avatar.skins[static_cast<std::size_t>(mesh.skin)].joints.size();
        for (const auto& j : primitive.joints)
          for (auto index : j)
            if (index >= joint_count)
              fail("{}: {}: JOINTS_0 value {} is beyond the skin's {} joints", name, what, index,
                   joint_count);
      }
      mesh.primitives.push_back(std::move(primitive));
    }
    mesh.target_names = target_names_for(document, static_cast<std::size_t>(source.mesh), target_count);
    mesh.default_weights.assign(target_count, 0.0f);
    for (std::size_t t = 0; t < target_count && t < gltf_mesh.weights.size(); ++t)
      mesh.default_weights[t] = static_cast<float>(gltf_mesh.weights[t]);
    avatar.nodes[n].mesh = static_cast<int>(avatar.meshes.size());
    instances[static_cast<std::size_t>(source.mesh)].push_back(avatar.nodes[n].mesh);
    avatar.meshes.push_back(std::move(mesh));
  }

  read_vrm(document, avatar, instances, name);
  if (avatar.humanoid.source == Humanoid::Source::none) map_humanoid_by_names(avatar);
  return avatar;
}

Avatar load_avatar(const std::filesystem::path& path, const LoadOptions& options) {
  auto bytes = read_file(path);
  return load_avatar_from_memory(bytes, path.string(), path.parent_path(), options);
}

}  // namespace orate::avatar
