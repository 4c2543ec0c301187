// Loading hand-made GLB files: geometry, skins, morph targets, materials, textures, extensions.
#include <gtest/gtest.h>
#include <meshoptimizer.h>
#include <webp/encode.h>

extern "C" {
// From libstb (Debian libstb-dev): a PNG encoder for the test textures.
unsigned char* stbi_write_png_to_mem(const unsigned char* pixels, int stride_bytes, int x, int y,
                                     int n, int* out_len);
}

#include "glb_builder.hpp"
#include "orate/avatar/avatar.hpp"
#include "orate/core/error.hpp"

namespace orate::avatar {
namespace {

using test::GlbBuilder;
using test::kFloat;

constexpr float kExact = 1e-6f;
// 16-bit normalised values are exact to 1/65535; 8-bit signed ones to 1/127.
constexpr float kShortQuantum = 1.0f / 32767.0f;
constexpr float kByteQuantum = 1.0f / 127.0f;

Avatar load(const GlbBuilder& glb, const std::string& name = "test.glb") {
  auto bytes = glb.bytes();
  return load_avatar_from_memory(bytes, name);
}

TEST(AvatarLoad, SkinnedTriangleGeometrySkinAndTargets) {
  auto avatar = load(test::skinned_triangle());
  ASSERT_EQ(avatar.meshes.size(), 1u);
  const auto& mesh = avatar.meshes[0];
  EXPECT_EQ(mesh.name, "Body");
  ASSERT_EQ(mesh.primitives.size(), 1u);
  const auto& p = mesh.primitives[0];
  EXPECT_EQ(p.vertex_count(), 3u);
  EXPECT_EQ(p.triangle_count(), 1u);
  EXPECT_NEAR(p.positions[1].x(), 1.0f, kExact);
  EXPECT_NEAR(p.normals[2].z(), 1.0f, kExact);
  EXPECT_NEAR(p.uvs[2].y(), 1.0f, kExact);
  ASSERT_EQ(p.joints.size(), 3u);
  EXPECT_EQ(p.joints[0][0], 0);
  EXPECT_NEAR(p.weights[0][0], 1.0f, kExact);
  EXPECT_EQ(p.indices, (std::vector<std::uint32_t>{0, 1, 2}));

  ASSERT_EQ(avatar.skins.size(), 1u);
  EXPECT_EQ(avatar.skins[0].joints, (std::vector<int>{1, 2}));
  EXPECT_NEAR(avatar.skins[0].inverse_bind_matrices[1](1, 3), -1.2f, kExact);
  EXPECT_EQ(mesh.skin, 0);
  EXPECT_EQ(avatar.nodes[2].parent, 1);
  EXPECT_NEAR(avatar.rest_world_transforms()[2].translation().y(), 1.2f, kExact);

  EXPECT_EQ(mesh.target_names, (std::vector<std::string>{"jawOpen", "smile"}));
  ASSERT_EQ(p.targets.size(), 2u);
  EXPECT_NEAR(p.targets[1].position_deltas[0].y(), 0.2f, kExact);
  auto refs = avatar.morph_targets_named("smile");
  ASSERT_EQ(refs.size(), 1u);
  EXPECT_EQ(refs[0].target, 1);

  ASSERT_EQ(avatar.materials.size(), 1u);
  EXPECT_NEAR(avatar.materials[0].base_color_factor[1], 0.25f, kExact);
  EXPECT_EQ(avatar.materials[0].base_color_texture, -1);

  auto bounds = avatar.rest_bounds();  // identity skinning: the triangle itself
  EXPECT_NEAR(bounds.max.x(), 1.0f, kExact);
  EXPECT_NEAR(bounds.max.y(), 1.0f, kExact);
  EXPECT_NEAR(bounds.min.y(), 0.0f, kExact);
  EXPECT_NO_THROW(require_skinned(avatar));
}

TEST(AvatarLoad, TargetNamesFromPrimitiveExtrasAndDefaults) {
  auto glb = test::skinned_triangle({"a", "b"});
  glb.json["meshes"][0].erase("extras");
  glb.json["meshes"][0]["primitives"][0]["extras"] = {{"targetNames", {"viseme_aa"}}};
  auto avatar = load(glb);
  // The second target has no name in the file.
  EXPECT_EQ(avatar.meshes[0].target_names, (std::vector<std::string>{"viseme_aa", "target_1"}));
}

TEST(AvatarLoad, MatrixNodeIsSplitIntoTrs) {
  auto glb = test::skinned_triangle();
  // Translation (1, 2, 3), 90 degrees about Z, uniform scale 2.
  glb.json["nodes"][0]["matrix"] = {0, 2, 0, 0, -2, 0, 0, 0, 0, 0, 2, 0, 1, 2, 3, 1};
  auto avatar = load(glb);
  const auto& node = avatar.nodes[0];
  EXPECT_NEAR(node.translation.z(), 3.0f, kExact);
  EXPECT_NEAR(node.scale.x(), 2.0f, kExact);
  Vec3 x_axis = node.rotation * Vec3::UnitX();
  EXPECT_NEAR(x_axis.y(), 1.0f, 1e-5f);
}

TEST(AvatarLoad, QuantizedAttributes) {
  GlbBuilder glb;
  glb.json["extensionsUsed"] = {"KHR_mesh_quantization"};
  glb.json["extensionsRequired"] = {"KHR_mesh_quantization"};
  // Positions as unsigned shorts (integers, dequantised by the node's scale), normals as
  // normalised bytes, UVs as normalised unsigned shorts: the usual gltfpack layout.
  std::vector<std::uint16_t> positions = {0, 0, 0, 0, 1000, 0, 0, 0, 0, 1000, 0, 0};  // padded to 8 bytes
  int pos = glb.add_accessor(glb.add_view(positions, 0, 8), test::kUnsignedShort, 3, "VEC3");
  std::vector<std::int8_t> normals = {0, 0, 127, 0, 0, 0, 127, 0, -127, 0, 0, 0};
  int nrm = glb.add_accessor(glb.add_view(normals, 0, 4), test::kByte, 3, "VEC3", true);
  std::vector<std::uint16_t> uvs = {0, 0, 65535, 0, 0, 32768};
  int uv = glb.add_accessor(glb.add_view(uvs), test::kUnsignedShort, 3, "VEC2", true);
  glb.push("meshes", {{"primitives",
                       {{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}}}}}}});
  glb.push("nodes", {{"name", "quantized"}, {"mesh", 0}, {"scale", {0.001, 0.001, 0.001}}});
  glb.json["scenes"] = {{{"nodes", {0}}}};
  auto avatar = load(glb);
  const auto& p = avatar.meshes[0].primitives[0];
  EXPECT_NEAR(p.positions[1].x(), 1000.0f, kExact);
  EXPECT_NEAR(p.positions[2].y(), 1000.0f, kExact);
  EXPECT_NEAR(p.normals[0].z(), 1.0f, kByteQuantum);
  EXPECT_NEAR(p.normals[2].x(), -1.0f, kByteQuantum);
  EXPECT_NEAR(p.uvs[1].x(), 1.0f, kExact);
  EXPECT_NEAR(p.uvs[2].y(), 0.5f, kShortQuantum);
  EXPECT_EQ(p.indices, (std::vector<std::uint32_t>{0, 1, 2}));  // non-indexed
  auto bounds = avatar.rest_bounds();  // through the node scale: metres
  EXPECT_NEAR(bounds.max.x(), 1.0f, 1e-5f);
}

TEST(AvatarLoad, SparseMorphTarget) {
  auto glb = test::skinned_triangle({"jawOpen"});
  // Replace the target with a sparse accessor: only vertex 2 moves, by (0, 0, 0.5).
  std::vector<std::uint16_t> rows = {2};
  std::vector<float> values = {0, 0, 0.5f};
  int rows_view = glb.add_view(rows);
  int values_view = glb.add_view(values);
  int sparse = glb.push("accessors", {{"componentType", kFloat},
                                      {"count", 3},
                                      {"type", "VEC3"},
                                      {"sparse",
                                       {{"count", 1},
                                        {"indices", {{"bufferView", rows_view}, {"componentType", test::kUnsignedShort}}},
                                        {"values", {{"bufferView", values_view}}}}}});
  glb.json["meshes"][0]["primitives"][0]["targets"][0]["POSITION"] = sparse;
  auto avatar = load(glb);
  const auto& deltas = avatar.meshes[0].primitives[0].targets[0].position_deltas;
  EXPECT_NEAR(deltas[0].norm(), 0.0f, kExact);
  EXPECT_NEAR(deltas[2].z(), 0.5f, kExact);
}

TEST(AvatarLoad, MeshoptCompressedBuffers) {
  GlbBuilder glb;
  glb.json["extensionsUsed"] = {"EXT_meshopt_compression"};
  glb.json["extensionsRequired"] = {"EXT_meshopt_compression"};
  std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  std::vector<std::uint32_t> indices = {0, 1, 2, 2, 1, 3};
  constexpr std::size_t kVertexBytes = 12, kVertices = 4;
  std::vector<std::uint8_t> encoded_vertices(meshopt_encodeVertexBufferBound(kVertices, kVertexBytes));
  encoded_vertices.resize(meshopt_encodeVertexBuffer(encoded_vertices.data(), encoded_vertices.size(),
                                                     positions.data(), kVertices, kVertexBytes));
  std::vector<std::uint8_t> encoded_indices(meshopt_encodeIndexBufferBound(indices.size(), kVertices));
  encoded_indices.resize(meshopt_encodeIndexBuffer(encoded_indices.data(), encoded_indices.size(),
                                                   indices.data(), indices.size()));
  // Octahedral-filtered normals (8-bit: x, y, "one", unused): +X and +Z.
  std::vector<std::int8_t> oct = {127, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0};
  std::vector<std::uint8_t> encoded_normals(meshopt_encodeVertexBufferBound(kVertices, 4));
  encoded_normals.resize(meshopt_encodeVertexBuffer(encoded_normals.data(), encoded_normals.size(),
                                                    oct.data(), kVertices, 4));
  // Compressed bytes live in buffer 0 (the BIN chunk); buffer 1 is the data-less fallback that
  // the decoded views point into.
  int compressed_v = glb.add_view(encoded_vertices);
  int compressed_i = glb.add_view(encoded_indices);
  int compressed_n = glb.add_view(encoded_normals);
  auto source = [&glb](int view) { return glb.json["bufferViews"][view]; };
  auto ext = [&](int view, std::size_t stride, std::size_t count, const char* mode,
                 const char* filter) {
    nlohmann::json e = {{"buffer", 0},
                        {"byteOffset", source(view)["byteOffset"]},
                        {"byteLength", source(view)["byteLength"]},
                        {"byteStride", stride},
                        {"count", count},
                        {"mode", mode}};
    if (filter) e["filter"] = filter;
    return nlohmann::json{{"EXT_meshopt_compression", e}};
  };
  int vview = glb.push("bufferViews", {{"buffer", 1}, {"byteOffset", 0}, {"byteLength", 48},
                                       {"byteStride", 12},
                                       {"extensions", ext(compressed_v, 12, 4, "ATTRIBUTES", nullptr)}});
  int iview = glb.push("bufferViews", {{"buffer", 1}, {"byteOffset", 48}, {"byteLength", 24},
                                       {"extensions", ext(compressed_i, 4, 6, "TRIANGLES", nullptr)}});
  int nview = glb.push("bufferViews", {{"buffer", 1}, {"byteOffset", 72}, {"byteLength", 16},
                                       {"byteStride", 4},
                                       {"extensions", ext(compressed_n, 4, 4, "ATTRIBUTES", "OCTAHEDRAL")}});
  glb.json["buffers"] = {{}, {{"byteLength", 88},
                              {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}};
  int pos = glb.add_accessor(vview, kFloat, 4, "VEC3");
  int idx = glb.add_accessor(iview, test::kUnsignedInt, 6, "SCALAR");
  int nrm = glb.add_accessor(nview, test::kByte, 4, "VEC3", true);
  glb.push("meshes", {{"primitives", {{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}},
                                       {"indices", idx}}}}});
  glb.push("nodes", {{"mesh", 0}});
  glb.json["scenes"] = {{{"nodes", {0}}}};
  auto avatar = load(glb);
  const auto& p = avatar.meshes[0].primitives[0];
  ASSERT_EQ(p.vertex_count(), 4u);
  EXPECT_NEAR(p.positions[3].x(), 1.0f, kExact);
  EXPECT_NEAR(p.positions[3].y(), 1.0f, kExact);
  EXPECT_EQ(p.indices, indices);
  EXPECT_NEAR(p.normals[0].x(), 1.0f, kByteQuantum);
  EXPECT_NEAR(p.normals[1].z(), 1.0f, kByteQuantum);
}

std::vector<std::uint8_t> checker_rgba() {
  // 2x2: red, green / blue, half-transparent white.
  return {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 128};
}

GlbBuilder textured_triangle(const std::vector<std::uint8_t>& image, const std::string& mime,
                             bool webp_extension) {
  auto glb = test::skinned_triangle();
  int view = glb.add_view(image);
  glb.push("images", {{"name", "checker"}, {"bufferView", view}, {"mimeType", mime}});
  if (webp_extension) {
    glb.json["extensionsUsed"] = {"EXT_texture_webp"};
    glb.json["extensionsRequired"] = {"EXT_texture_webp"};
    glb.push("textures", {{"extensions", {{"EXT_texture_webp", {{"source", 0}}}}}});
  } else {
    glb.push("textures", {{"source", 0}});
  }
  glb.json["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
  return glb;
}

void expect_checker(const Avatar& avatar) {
  ASSERT_EQ(avatar.textures.size(), 1u);
  const auto& t = avatar.textures[0];
  EXPECT_EQ(t.width, 2);
  EXPECT_EQ(t.height, 2);
  EXPECT_EQ(t.rgba, checker_rgba());
  EXPECT_EQ(avatar.materials[0].base_color_texture, 0);
}

TEST(AvatarLoad, PngTextureDecodedToRgba8) {
  auto pixels = checker_rgba();
  int length = 0;
  unsigned char* png = stbi_write_png_to_mem(pixels.data(), 8, 2, 2, 4, &length);
  ASSERT_NE(png, nullptr);
  std::vector<std::uint8_t> bytes(png, png + length);
  std::free(png);
  auto avatar = load(textured_triangle(bytes, "image/png", false));
  expect_checker(avatar);
  EXPECT_EQ(avatar.textures[0].mime_type, "image/png");
}

TEST(AvatarLoad, WebpTextureThroughExtension) {
  auto pixels = checker_rgba();
  std::uint8_t* webp = nullptr;
  std::size_t size = WebPEncodeLosslessRGBA(pixels.data(), 2, 2, 8, &webp);
  ASSERT_GT(size, 0u);
  std::vector<std::uint8_t> bytes(webp, webp + size);
  WebPFree(webp);
  auto avatar = load(textured_triangle(bytes, "image/webp", true));
  expect_checker(avatar);
  EXPECT_EQ(avatar.textures[0].mime_type, "image/webp");
}

TEST(AvatarLoad, TexturesLeftUndecodedOnRequest) {
  auto pixels = checker_rgba();
  std::uint8_t* webp = nullptr;
  std::size_t size = WebPEncodeLosslessRGBA(pixels.data(), 2, 2, 8, &webp);
  std::vector<std::uint8_t> bytes(webp, webp + size);
  WebPFree(webp);
  auto glb_bytes = textured_triangle(bytes, "image/webp", true).bytes();
  auto avatar = load_avatar_from_memory(glb_bytes, "t.glb", {}, {.decode_textures = false});
  EXPECT_TRUE(avatar.textures[0].rgba.empty());
  EXPECT_EQ(avatar.textures[0].width, 2);  // WebP header still read
}

TEST(AvatarLoad, VrmZeroHumanoidAndBlendShapes) {
  auto glb = test::skinned_triangle({"Fcl_MTH_A", "Fcl_ALL_Joy"});
  glb.push("nodes", {{"name", "J_Bip_L_Thumb1"}});  // node 4
  glb.json["extensions"]["VRM"] = {
      {"humanoid",
       {{"humanBones",
         {{{"bone", "hips"}, {"node", 1}},
          {{"bone", "spine"}, {"node", 2}},
          {{"bone", "leftThumbProximal"}, {"node", 4}},
          {{"bone", "leftEye"}, {"node", 2}}}}}},
      {"blendShapeMaster",
       {{"blendShapeGroups",
         {{{"name", "A"}, {"presetName", "a"}, {"binds", {{{"mesh", 0}, {"index", 0}, {"weight", 100}}}}},
          {{"name", "Joy"}, {"presetName", "joy"}, {"binds", {{{"mesh", 0}, {"index", 1}, {"weight", 50}}}}},
          {{"name", "Smirk"}, {"presetName", "unknown"}, {"binds", nlohmann::json::array()}}}}}}};
  auto avatar = load(glb);
  EXPECT_EQ(avatar.humanoid.source, Humanoid::Source::vrm0);
  EXPECT_EQ(avatar.humanoid.require(motion::Bone::hips), 1);
  EXPECT_EQ(avatar.humanoid.require(motion::Bone::spine), 2);
  // VRM 0.x's thumb "proximal" is VRM 1.0's "metacarpal".
  EXPECT_EQ(avatar.humanoid.find(motion::Bone::left_thumb_metacarpal), 4);
  EXPECT_EQ(avatar.humanoid.left_eye, 2);
  const auto* aa = avatar.find_expression("aa");
  ASSERT_NE(aa, nullptr);
  EXPECT_TRUE(aa->preset);
  ASSERT_EQ(aa->binds.size(), 1u);
  EXPECT_NEAR(aa->binds[0].weight, 1.0f, kExact);
  const auto* happy = avatar.find_expression("happy");
  ASSERT_NE(happy, nullptr);
  EXPECT_NEAR(happy->binds[0].weight, 0.5f, kExact);
  EXPECT_EQ(happy->binds[0].target.target, 1);
  const auto* smirk = avatar.find_expression("Smirk");
  ASSERT_NE(smirk, nullptr);
  EXPECT_FALSE(smirk->preset);
}

TEST(AvatarLoad, VrmOneHumanoidAndExpressions) {
  auto glb = test::skinned_triangle({"mouth_a", "eyes_closed"});
  glb.json["extensions"]["VRMC_vrm"] = {
      {"specVersion", "1.0"},
      {"humanoid", {{"humanBones", {{"hips", {{"node", 1}}}, {"chest", {{"node", 2}}}}}}},
      {"expressions",
       {{"preset",
         {{"aa", {{"morphTargetBinds", {{{"node", 3}, {"index", 0}, {"weight", 1.0}}}}}},
          {"blink", {{"isBinary", true},
                     {"morphTargetBinds", {{{"node", 3}, {"index", 1}, {"weight", 0.8}}}}}}}},
        {"custom", {{"wink", {{"morphTargetBinds", nlohmann::json::array()}}}}}}}};
  auto avatar = load(glb);
  EXPECT_EQ(avatar.humanoid.source, Humanoid::Source::vrm1);
  EXPECT_EQ(avatar.humanoid.find(motion::Bone::chest), 2);
  const auto* blink = avatar.find_expression("blink");
  ASSERT_NE(blink, nullptr);
  EXPECT_TRUE(blink->binary);
  EXPECT_NEAR(blink->binds[0].weight, 0.8f, kExact);
  EXPECT_EQ(blink->binds[0].target.mesh, 0);
  ASSERT_NE(avatar.find_expression("wink"), nullptr);
  EXPECT_FALSE(avatar.find_expression("wink")->preset);
}

TEST(AvatarLoad, HumanoidFromMixamoNames) {
  auto avatar = load(test::skinned_triangle());
  EXPECT_EQ(avatar.humanoid.source, Humanoid::Source::names);
  EXPECT_EQ(avatar.humanoid.find(motion::Bone::hips), 1);
  EXPECT_EQ(avatar.humanoid.find(motion::Bone::spine), 2);
  EXPECT_FALSE(avatar.humanoid.missing_required().empty());  // two joints are not a body
}

}  // namespace
}  // namespace orate::avatar
