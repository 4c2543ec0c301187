// Writing avatars as GLB (glb_writer.hpp) and reading them back with load_avatar: a hand-built
// skinned box with a sparse and a dense morph target, two materials and a texture; the wider
// index and joint types; the inputs the writer refuses; and the shared test avatar
// (../shared/data/avatars/brunette-t.glb) through load, write, load.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>

#include "orate/avatar/glb_writer.hpp"
#include "orate/core/error.hpp"
#include "test_data.hpp"

namespace orate::avatar {
namespace {

using nlohmann::json;

constexpr float kTolerance = 1e-6f;
// glTF componentType and bufferView.target values.
constexpr int kUnsignedByte = 5121;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

constexpr std::size_t kBoxVertices = 24;  // 6 faces of 4 corners, each with its face's normal

template <typename A, typename B>
float max_difference(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

// The JSON chunk of a GLB (it starts after the 12-byte header and its own 8-byte chunk header).
json glb_json(const std::vector<std::uint8_t>& glb) {
  std::uint32_t length = 0;
  std::memcpy(&length, glb.data() + 12, sizeof length);
  return json::parse(glb.begin() + 20, glb.begin() + 20 + length);
}

// Nodes Hips (1 m up), BoxMesh (a root) and Spine (Hips' child 0.5 m above it, turned 30 degrees
// about Z, scaled 2 in Y); the joints are Hips and Spine. Two meshes, in the order of their nodes
// (the order load_avatar gives them):
// - "Box" on BoxMesh: a 1 m cube from y = 0.5 to 1.5 skinned to the joints, its lower
//   vertices on Hips, its upper ones shared 1:3 with Spine (vertex 0's weights 1 and 3 are not
//   normalised); target "jawOpen" lifts the top face's four vertices (sparse), "smile" moves every
//   vertex but the first and every normal (dense); material "Skin" with a 4x4 texture.
// - "Visor": a rigid triangle on Spine with a non-unit normal, material "Visor" (blended, the
//   texture as its normal map).
Avatar box_avatar() {
  Avatar avatar;
  avatar.source = "box";
  avatar.nodes.resize(3);
  Node& hips = avatar.nodes[0];
  hips.name = "Hips";
  hips.translation = {0.0f, 1.0f, 0.0f};
  hips.children = {2};
  Node& body = avatar.nodes[1];
  body.name = "BoxMesh";
  body.mesh = 0;
  Node& spine = avatar.nodes[2];
  spine.name = "Spine";
  spine.parent = 0;
  spine.translation = {0.0f, 0.5f, 0.0f};
  spine.rotation = Quat(Eigen::AngleAxisf(std::numbers::pi_v<float> / 6, Vec3::UnitZ()));
  spine.scale = {1.0f, 2.0f, 1.0f};
  spine.mesh = 1;
  avatar.scene_roots = {0, 1};

  Primitive box;
  for (int axis = 0; axis < 3; ++axis)
    for (float side : {-1.0f, 1.0f}) {
      const Vec3 normal = side * Vec3::Unit(axis);
      const Vec3 u_axis = Vec3::Unit((axis + 1) % 3), v_axis = Vec3::Unit((axis + 2) % 3);
      const auto first = static_cast<std::uint32_t>(box.positions.size());
      for (auto [cu, cv] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}}) {
        const Vec3 at = Vec3(0.0f, 1.0f, 0.0f) + 0.5f * normal +
                        (static_cast<float>(cu) - 0.5f) * u_axis +
                        (static_cast<float>(cv) - 0.5f) * v_axis;
        box.positions.push_back(at);
        box.normals.push_back(normal);
        box.uvs.emplace_back(static_cast<float>(cu), static_cast<float>(cv));
        const bool upper = at.y() > 1.0f;
        box.joints.push_back({0, static_cast<std::uint16_t>(upper ? 1 : 0), 0, 0});
        box.weights.push_back(upper ? Vec4(0.25f, 0.75f, 0.0f, 0.0f)
                                    : Vec4(1.0f, 0.0f, 0.0f, 0.0f));
      }
      box.indices.insert(box.indices.end(),
                         {first, first + 1, first + 2, first, first + 2, first + 3});
    }
  box.joints[0] = {0, 1, 0, 0};
  box.weights[0] = {1.0f, 3.0f, 0.0f, 0.0f};
  box.material = 0;
  MorphTarget jaw_open, smile;
  jaw_open.position_deltas.assign(kBoxVertices, Vec3::Zero());
  for (std::size_t v = 0; v < kBoxVertices; ++v)
    if (box.normals[v].y() > 0.5f) jaw_open.position_deltas[v] = {0.0f, 0.1f, 0.0f};
  for (std::size_t v = 0; v < kBoxVertices; ++v) {
    const auto f = static_cast<float>(v);
    smile.position_deltas.emplace_back(0.01f * f, 0.0f, -0.02f * f);
    smile.normal_deltas.emplace_back(0.0f, 0.001f * (f + 1.0f), 0.0f);
  }
  box.targets = {jaw_open, smile};
  Mesh box_mesh;
  box_mesh.name = "Box";
  box_mesh.node = 1;
  box_mesh.skin = 0;
  box_mesh.primitives = {box};
  box_mesh.target_names = {"jawOpen", "smile"};
  box_mesh.default_weights = {0.0f, 0.25f};

  Primitive visor;
  visor.positions = {{0.0f, 0.0f, 0.1f}, {0.2f, 0.0f, 0.1f}, {0.0f, 0.2f, 0.1f}};
  visor.normals.assign(3, Vec3(0.0f, 0.0f, 2.0f));
  visor.uvs = {{0.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}};
  visor.indices = {0, 1, 2};
  visor.material = 1;
  Mesh visor_mesh;
  visor_mesh.name = "Visor";
  visor_mesh.node = 2;
  visor_mesh.primitives = {visor};
  avatar.meshes = {box_mesh, visor_mesh};

  Skin skin;
  skin.name = "Rig";
  skin.joints = {0, 2};
  skin.skeleton = 0;
  const auto world = avatar.rest_world_transforms();
  for (int joint : skin.joints)
    skin.inverse_bind_matrices.push_back(world[static_cast<std::size_t>(joint)].inverse().matrix());
  avatar.skins = {skin};

  Material skin_material;
  skin_material.name = "Skin";
  skin_material.base_color_factor = {0.8f, 0.6f, 0.5f, 1.0f};
  skin_material.base_color_texture = 0;
  skin_material.metallic_factor = 0.0f;
  skin_material.roughness_factor = 0.7f;
  skin_material.alpha_mode = AlphaMode::mask;
  skin_material.alpha_cutoff = 0.3f;
  skin_material.double_sided = true;
  Material visor_material;
  visor_material.name = "Visor";
  visor_material.normal_texture = 0;
  visor_material.alpha_mode = AlphaMode::blend;
  avatar.materials = {skin_material, visor_material};

  Texture checker;
  checker.name = "checker";
  checker.mime_type = "image/png";
  checker.width = checker.height = 4;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x)
      checker.rgba.insert(
          checker.rgba.end(),
          {static_cast<std::uint8_t>(x * 60), static_cast<std::uint8_t>(y * 60),
           static_cast<std::uint8_t>((x + y) * 30), static_cast<std::uint8_t>(255 - x * 10)});
  avatar.textures = {checker};
  return avatar;
}

class GlbWriter : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = orate::test::temp_dir("glb-writer"); }
  std::filesystem::path dir_;
};

TEST_F(GlbWriter, HandBuiltAvatarLoadsBack) {
  const Avatar original = box_avatar();
  const auto path = dir_ / "box.glb";
  write_avatar_glb(original, path);
  const Avatar loaded = load_avatar(path);
  EXPECT_EQ(loaded.generator, "orate");

  ASSERT_EQ(loaded.nodes.size(), original.nodes.size());
  EXPECT_EQ(loaded.scene_roots, original.scene_roots);
  for (std::size_t i = 0; i < original.nodes.size(); ++i) {
    const Node &want = original.nodes[i], &got = loaded.nodes[i];
    SCOPED_TRACE(want.name);
    EXPECT_EQ(got.name, want.name);
    EXPECT_EQ(got.parent, want.parent);
    EXPECT_EQ(got.children, want.children);
    EXPECT_EQ(got.mesh, want.mesh);
    EXPECT_LE(max_difference(got.translation, want.translation), kTolerance);
    EXPECT_LE(max_difference(got.rotation.coeffs(), want.rotation.coeffs()), kTolerance);
    EXPECT_LE(max_difference(got.scale, want.scale), kTolerance);
  }

  ASSERT_EQ(loaded.meshes.size(), original.meshes.size());
  for (std::size_t m = 0; m < original.meshes.size(); ++m) {
    const Mesh &want = original.meshes[m], &got = loaded.meshes[m];
    SCOPED_TRACE(want.name);
    EXPECT_EQ(got.name, want.name);
    EXPECT_EQ(got.node, want.node);
    EXPECT_EQ(got.skin, want.skin);
    EXPECT_EQ(got.target_names, want.target_names);
    EXPECT_EQ(got.default_weights.size(), want.target_names.size());
    for (std::size_t t = 0; t < want.default_weights.size(); ++t)
      EXPECT_NEAR(got.default_weights[t], want.default_weights[t], kTolerance);
    ASSERT_EQ(got.primitives.size(), 1u);
    const Primitive &a = want.primitives[0], &b = got.primitives[0];
    ASSERT_EQ(b.vertex_count(), a.vertex_count());
    EXPECT_EQ(b.indices, a.indices);
    EXPECT_EQ(b.material, a.material);
    ASSERT_EQ(b.normals.size(), a.normals.size());
    ASSERT_EQ(b.uvs.size(), a.uvs.size());
    ASSERT_EQ(b.joints.size(), a.joints.size());
    for (std::size_t v = 0; v < a.vertex_count(); ++v) {
      EXPECT_LE(max_difference(b.positions[v], a.positions[v]), kTolerance) << v;
      EXPECT_LE(max_difference(b.normals[v], a.normals[v].normalized()), kTolerance) << v;
      EXPECT_LE(max_difference(b.uvs[v], a.uvs[v]), kTolerance) << v;
      if (a.joints.empty()) continue;
      EXPECT_EQ(b.joints[v], a.joints[v]) << v;
      EXPECT_LE(max_difference(b.weights[v], a.weights[v] / a.weights[v].sum()), kTolerance) << v;
    }
    ASSERT_EQ(b.targets.size(), a.targets.size());
    for (std::size_t t = 0; t < a.targets.size(); ++t) {
      const MorphTarget &ta = a.targets[t], &tb = b.targets[t];
      ASSERT_EQ(tb.position_deltas.size(), a.vertex_count());
      // A target without normal deltas beside one with them is written with zero ones.
      ASSERT_EQ(tb.normal_deltas.size(), a.vertex_count());
      for (std::size_t v = 0; v < a.vertex_count(); ++v) {
        EXPECT_LE(max_difference(tb.position_deltas[v], ta.position_deltas[v]), kTolerance);
        const Vec3 normal_delta = ta.normal_deltas.empty() ? Vec3::Zero() : ta.normal_deltas[v];
        EXPECT_LE(max_difference(tb.normal_deltas[v], normal_delta), kTolerance);
      }
    }
  }
  // Vertex 0's weights 1 and 3 come back normalised.
  EXPECT_NEAR(loaded.meshes[0].primitives[0].weights[0].y(), 0.75f, kTolerance);

  ASSERT_EQ(loaded.skins.size(), 1u);
  EXPECT_EQ(loaded.skins[0].name, "Rig");
  EXPECT_EQ(loaded.skins[0].joints, original.skins[0].joints);
  EXPECT_EQ(loaded.skins[0].skeleton, 0);
  ASSERT_EQ(loaded.skins[0].inverse_bind_matrices.size(), 2u);
  for (std::size_t j = 0; j < 2; ++j)
    EXPECT_LE(max_difference(loaded.skins[0].inverse_bind_matrices[j],
                             original.skins[0].inverse_bind_matrices[j]),
              kTolerance);

  ASSERT_EQ(loaded.materials.size(), original.materials.size());
  for (std::size_t m = 0; m < original.materials.size(); ++m) {
    const Material &want = original.materials[m], &got = loaded.materials[m];
    SCOPED_TRACE(want.name);
    EXPECT_EQ(got.name, want.name);
    EXPECT_LE(max_difference(got.base_color_factor, want.base_color_factor), kTolerance);
    EXPECT_EQ(got.base_color_texture, want.base_color_texture);
    EXPECT_EQ(got.base_color_uv_set, want.base_color_uv_set);
    EXPECT_EQ(got.normal_texture, want.normal_texture);
    EXPECT_NEAR(got.metallic_factor, want.metallic_factor, kTolerance);
    EXPECT_NEAR(got.roughness_factor, want.roughness_factor, kTolerance);
    EXPECT_EQ(got.alpha_mode, want.alpha_mode);
    if (want.alpha_mode == AlphaMode::mask) {
      EXPECT_NEAR(got.alpha_cutoff, want.alpha_cutoff, kTolerance);
    }
    EXPECT_EQ(got.double_sided, want.double_sided);
  }

  ASSERT_EQ(loaded.textures.size(), 1u);
  EXPECT_EQ(loaded.textures[0].name, "checker");
  EXPECT_EQ(loaded.textures[0].mime_type, "image/png");
  EXPECT_EQ(loaded.textures[0].width, 4);
  EXPECT_EQ(loaded.textures[0].height, 4);
  EXPECT_EQ(loaded.textures[0].rgba, original.textures[0].rgba);
}

TEST_F(GlbWriter, DocumentLayout) {
  const auto document = glb_json(avatar_glb_bytes(box_avatar(), {.generator = "box test"}));
  EXPECT_EQ(document["asset"]["version"], "2.0");
  EXPECT_EQ(document["asset"]["generator"], "box test");
  EXPECT_EQ(document["scenes"][0]["nodes"], json({0, 1}));

  // Identity parts of a node's TRS are left out.
  const auto& nodes = document["nodes"];
  EXPECT_TRUE(nodes[0].contains("translation"));
  EXPECT_FALSE(nodes[0].contains("rotation") || nodes[0].contains("scale"));
  EXPECT_FALSE(nodes[1].contains("translation") || nodes[1].contains("rotation") ||
               nodes[1].contains("scale"));
  EXPECT_TRUE(nodes[2].contains("translation") && nodes[2].contains("rotation") &&
              nodes[2].contains("scale"));
  EXPECT_EQ(nodes[1]["mesh"], 0);
  EXPECT_EQ(nodes[1]["skin"], 0);
  EXPECT_EQ(nodes[2]["mesh"], 1);
  EXPECT_FALSE(nodes[2].contains("skin"));

  const auto& accessors = document["accessors"];
  const auto& views = document["bufferViews"];
  const auto accessor = [&](const json& index) -> const json& {
    return accessors[index.get<std::size_t>()];
  };
  const auto view_target = [&](const json& index) {
    return views[index.get<std::size_t>()].value("target", 0);
  };
  const auto& mesh = document["meshes"][0];
  EXPECT_EQ(mesh["extras"]["targetNames"], json({"jawOpen", "smile"}));
  EXPECT_EQ(mesh["weights"].size(), 2u);
  const auto& primitive = mesh["primitives"][0];
  for (const auto& [name, index] : primitive["attributes"].items()) {
    EXPECT_EQ(view_target(accessor(index)["bufferView"]), kArrayBuffer) << name;
    EXPECT_EQ(accessor(index)["count"], kBoxVertices) << name;
  }
  EXPECT_EQ(accessor(primitive["attributes"]["JOINTS_0"])["componentType"], kUnsignedByte);
  EXPECT_TRUE(accessor(primitive["attributes"]["POSITION"]).contains("min"));
  EXPECT_EQ(accessor(primitive["indices"])["componentType"], kUnsignedShort);
  EXPECT_EQ(view_target(accessor(primitive["indices"])["bufferView"]), kElementArrayBuffer);

  // jawOpen's positions: sparse over zeros, bounds including the zeros; its normals: zeros, no
  // data. smile: dense.
  const auto& jaw_open = accessor(primitive["targets"][0]["POSITION"]);
  EXPECT_FALSE(jaw_open.contains("bufferView"));
  ASSERT_TRUE(jaw_open.contains("sparse"));
  EXPECT_EQ(jaw_open["sparse"]["count"], 4);
  EXPECT_EQ(jaw_open["sparse"]["indices"]["componentType"], kUnsignedByte);
  EXPECT_EQ(view_target(jaw_open["sparse"]["indices"]["bufferView"]), 0);
  EXPECT_EQ(view_target(jaw_open["sparse"]["values"]["bufferView"]), 0);
  EXPECT_EQ(jaw_open["min"], json({0.0, 0.0, 0.0}));
  EXPECT_NEAR(jaw_open["max"][1].get<double>(), 0.1, kTolerance);
  const auto& jaw_open_normals = accessor(primitive["targets"][0]["NORMAL"]);
  EXPECT_FALSE(jaw_open_normals.contains("bufferView") || jaw_open_normals.contains("sparse"));
  const auto& smile = accessor(primitive["targets"][1]["POSITION"]);
  EXPECT_TRUE(smile.contains("bufferView"));
  EXPECT_FALSE(smile.contains("sparse"));
  EXPECT_TRUE(smile.contains("min") && smile.contains("max"));

  // Inverse bind matrices and images have views without a target; every view is 4-byte aligned.
  EXPECT_EQ(view_target(accessor(document["skins"][0]["inverseBindMatrices"])["bufferView"]), 0);
  EXPECT_EQ(accessor(document["skins"][0]["inverseBindMatrices"])["type"], "MAT4");
  EXPECT_EQ(document["skins"][0]["skeleton"], 0);
  EXPECT_EQ(document["images"][0]["mimeType"], "image/png");
  EXPECT_EQ(view_target(document["images"][0]["bufferView"]), 0);
  EXPECT_EQ(document["textures"][0], json({{"sampler", 0}, {"source", 0}}));
  EXPECT_EQ(document["samplers"][0]["magFilter"], 9729);  // LINEAR
  EXPECT_EQ(document["samplers"][0]["wrapS"], 10497);     // REPEAT
  for (const auto& view : views) EXPECT_EQ(view["byteOffset"].get<std::size_t>() % 4, 0u);

  const auto& skin_material = document["materials"][0];
  EXPECT_EQ(skin_material["alphaMode"], "MASK");
  EXPECT_EQ(skin_material["doubleSided"], true);
  EXPECT_EQ(skin_material["pbrMetallicRoughness"]["baseColorTexture"],
            json({{"index", 0}, {"texCoord", 0}}));
  EXPECT_EQ(document["materials"][1]["normalTexture"]["index"], 0);
  EXPECT_FALSE(document["materials"][1].contains("alphaCutoff"));  // only for MASK
}

TEST_F(GlbWriter, DenseTargetsWhenSparseIsOff) {
  const Avatar avatar = box_avatar();
  const auto sparse = avatar_glb_bytes(avatar);
  const auto dense = avatar_glb_bytes(avatar, {.sparse_targets = false});
  EXPECT_LT(sparse.size(), dense.size());
  for (const auto& accessor : glb_json(dense)["accessors"]) {
    EXPECT_FALSE(accessor.contains("sparse"));
    EXPECT_TRUE(accessor.contains("bufferView"));
  }
  const Avatar a = load_avatar_from_memory(sparse, "sparse.glb");
  const Avatar b = load_avatar_from_memory(dense, "dense.glb");
  for (std::size_t t = 0; t < 2; ++t)
    for (std::size_t v = 0; v < kBoxVertices; ++v) {
      const auto &ta = a.meshes[0].primitives[0].targets[t],
                 &tb = b.meshes[0].primitives[0].targets[t];
      EXPECT_EQ(ta.position_deltas[v], tb.position_deltas[v]);
      EXPECT_EQ(ta.normal_deltas[v], tb.normal_deltas[v]);
    }
}

// 65,536 vertices need 32-bit indices (and 16-bit sparse indices); a joint index of 299 needs
// 16-bit joints.
TEST_F(GlbWriter, WiderIndexAndJointTypes) {
  constexpr std::size_t kVertices = 65536;
  constexpr std::uint16_t kLastJoint = 299;
  Avatar avatar;
  avatar.nodes.resize(kLastJoint + 2);
  Skin skin;
  for (int j = 0; j <= kLastJoint; ++j) skin.joints.push_back(j);
  avatar.skins = {skin};
  Primitive strip;
  for (std::size_t v = 0; v < kVertices; ++v) {
    strip.positions.emplace_back(static_cast<float>(v % 256), static_cast<float>(v / 256), 0.0f);
    strip.joints.push_back({0, 0, 0, 0});
    strip.weights.emplace_back(1.0f, 0.0f, 0.0f, 0.0f);
  }
  strip.joints.back() = {kLastJoint, 0, 0, 0};
  strip.indices = {0, 1, static_cast<std::uint32_t>(kVertices - 1)};
  MorphTarget target;
  target.position_deltas.assign(kVertices, Vec3::Zero());
  target.position_deltas.back() = {0.0f, 0.0f, 1.0f};
  strip.targets = {target};
  Mesh mesh;
  mesh.name = "Strip";
  mesh.node = kLastJoint + 1;
  mesh.skin = 0;
  mesh.primitives = {strip};
  mesh.target_names = {"bulge"};
  avatar.meshes = {mesh};

  const auto glb = avatar_glb_bytes(avatar);
  const auto document = glb_json(glb);
  const auto& primitive = document["meshes"][0]["primitives"][0];
  const auto& accessors = document["accessors"];
  EXPECT_EQ(accessors[primitive["indices"].get<std::size_t>()]["componentType"], kUnsignedInt);
  EXPECT_EQ(accessors[primitive["attributes"]["JOINTS_0"].get<std::size_t>()]["componentType"],
            kUnsignedShort);
  EXPECT_EQ(accessors[primitive["targets"][0]["POSITION"].get<std::size_t>()]["sparse"]["indices"]
                     ["componentType"],
            kUnsignedShort);
  const Avatar loaded = load_avatar_from_memory(glb, "strip.glb");
  const Primitive& p = loaded.meshes[0].primitives[0];
  EXPECT_EQ(p.indices, strip.indices);
  EXPECT_EQ(p.joints.back()[0], kLastJoint);
  EXPECT_EQ(p.targets[0].position_deltas.back(), Vec3(0.0f, 0.0f, 1.0f));
  EXPECT_EQ(p.targets[0].position_deltas.front(), Vec3::Zero());
}

// Each case spoils the box avatar one way; the message names the output file and the part.
TEST_F(GlbWriter, RefusesInvalidAvatars) {
  constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
  struct Case {
    const char* name;
    std::function<void(Avatar&)> spoil;
    const char* message;
  };
  const auto box = [](Avatar& a) -> Primitive& { return a.meshes[0].primitives[0]; };
  const std::vector<Case> cases = {
      {"normals shorter than positions", [&](Avatar& a) { box(a).normals.pop_back(); },
       "mesh 'Box' primitive 0: NORMAL has 23 values for 24 vertices"},
      {"uvs longer than positions", [&](Avatar& a) { box(a).uvs.emplace_back(0.0f, 0.0f); },
       "mesh 'Box' primitive 0: TEXCOORD_0 has 25 values for 24 vertices"},
      {"index out of range", [&](Avatar& a) { box(a).indices[5] = 24; },
       "mesh 'Box' primitive 0: index 24 (at 5) is beyond its 24 vertices"},
      {"target with the wrong vertex count",
       [&](Avatar& a) { box(a).targets[1].position_deltas.pop_back(); },
       "mesh 'Box' primitive 0: target 1 ('smile'): 23 position deltas for 24 vertices"},
      {"non-finite position", [&](Avatar& a) { box(a).positions[3].x() = kNan; },
       "mesh 'Box' primitive 0: non-finite value (nan) in POSITION at component 9"},
      {"non-finite delta", [&](Avatar& a) { box(a).targets[0].position_deltas[1].z() = kNan; },
       "mesh 'Box' primitive 0: target 0 ('jawOpen'): non-finite value (nan) in POSITION deltas"},
      {"zero normal", [&](Avatar& a) { box(a).normals[2] = Vec3::Zero(); },
       "mesh 'Box' primitive 0: NORMAL of vertex 2 is zero or not finite"},
      {"weights all zero", [&](Avatar& a) { box(a).weights[2] = Vec4::Zero(); },
       "mesh 'Box' primitive 0: WEIGHTS_0 of vertex 2 are all zero"},
      {"joint beyond the skin", [&](Avatar& a) { box(a).joints[0][1] = 2; },
       "mesh 'Box' primitive 0: JOINTS_0 value 2 of vertex 0 is beyond the skin's 2 joints"},
      {"a target name missing",
       [](Avatar& a) {
         a.meshes[0].target_names.pop_back();
         a.meshes[0].default_weights.clear();
       },
       "mesh 'Box' primitive 0: has 2 morph targets, the mesh names 1"},
      {"missing material", [&](Avatar& a) { box(a).material = 5; },
       "mesh 'Box' primitive 0: material 5 does not exist (2 materials)"},
      {"texture without uvs", [&](Avatar& a) { a.meshes[1].primitives[0].uvs.clear(); },
       "mesh 'Visor' primitive 0: material 'Visor' has a texture, but the primitive has no "
       "TEXCOORD_0"},
      {"mesh on no node", [](Avatar& a) { a.meshes[0].node = -1; },
       "mesh 'Box': its node -1 is not one of the 3 nodes"},
      {"two meshes on a node", [](Avatar& a) { a.meshes[1].node = 1; },
       "meshes 'Box' and 'Visor' are both on node 1"},
      {"non-finite node", [](Avatar& a) { a.nodes[0].translation.y() = kNan; },
       "node 0 ('Hips'): translation is not finite"},
      {"child without its parent", [](Avatar& a) { a.nodes[2].parent = -1; },
       "node 0 ('Hips'): lists child 2, whose parent is -1"},
      {"texture without pixels", [](Avatar& a) { a.textures[0].rgba.clear(); },
       "texture 0 ('checker'): 0 bytes of pixels for 4x4 RGBA8"},
      {"inverse bind matrices missing one",
       [](Avatar& a) { a.skins[0].inverse_bind_matrices.pop_back(); },
       "skin 0 ('Rig'): 1 inverse bind matrices for 2 joints"},
  };
  const auto path = dir_ / "bad.glb";
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    Avatar avatar = box_avatar();
    c.spoil(avatar);
    const std::string message = orate::test::error_of([&] { write_avatar_glb(avatar, path); });
    EXPECT_NE(message.find(path.string() + ": " + c.message), std::string::npos) << message;
    EXPECT_TRUE(std::filesystem::is_empty(dir_)) << "a file was left behind";
  }
}

TEST_F(GlbWriter, MissingOutputFolder) {
  const auto path = dir_ / "no-such-folder" / "box.glb";
  const std::string message = orate::test::error_of([&] { write_avatar_glb(box_avatar(), path); });
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_NE(message.find("does not exist"), std::string::npos) << message;
}

TEST_F(GlbWriter, SharedAvatarRoundTrips) {
  const auto source = orate::test::data_file("avatars/brunette-t.glb");
  if (source.empty()) GTEST_SKIP() << "shared data not available";
  const Avatar original = load_avatar(source);
  const auto path = dir_ / "brunette.glb";
  write_avatar_glb(original, path);
  const Avatar loaded = load_avatar(path);
  const auto sparse_bytes = std::filesystem::file_size(path);
  const auto dense_bytes = avatar_glb_bytes(original, {.sparse_targets = false}).size();
  EXPECT_LT(sparse_bytes, dense_bytes);
  RecordProperty("sparse_bytes", std::to_string(sparse_bytes));  // in --gtest_output=xml
  RecordProperty("dense_bytes", std::to_string(dense_bytes));

  EXPECT_EQ(loaded.vertex_count(), original.vertex_count());
  EXPECT_EQ(loaded.triangle_count(), original.triangle_count());
  EXPECT_EQ(loaded.morph_target_names(), original.morph_target_names());
  EXPECT_EQ(loaded.humanoid.mapped_count(), original.humanoid.mapped_count());
  ASSERT_EQ(loaded.meshes.size(), original.meshes.size());
  for (std::size_t m = 0; m < original.meshes.size(); ++m) {
    const Mesh &want = original.meshes[m], &got = loaded.meshes[m];
    SCOPED_TRACE(want.name);
    EXPECT_EQ(got.target_names, want.target_names);
    ASSERT_EQ(got.primitives.size(), want.primitives.size());
    for (std::size_t p = 0; p < want.primitives.size(); ++p) {
      const Primitive &a = want.primitives[p], &b = got.primitives[p];
      ASSERT_EQ(b.vertex_count(), a.vertex_count());
      EXPECT_EQ(b.indices, a.indices);
      float position_error = 0.0f, delta_error = 0.0f;
      for (std::size_t v = 0; v < a.vertex_count(); ++v)
        position_error = std::max(position_error, max_difference(b.positions[v], a.positions[v]));
      for (std::size_t t = 0; t < a.targets.size(); ++t)
        for (std::size_t v = 0; v < a.vertex_count(); ++v)
          delta_error = std::max(delta_error, max_difference(b.targets[t].position_deltas[v],
                                                             a.targets[t].position_deltas[v]));
      EXPECT_LE(position_error, kTolerance);
      EXPECT_LE(delta_error, kTolerance);
    }
  }
  ASSERT_EQ(loaded.textures.size(), original.textures.size());
  for (std::size_t t = 0; t < original.textures.size(); ++t)
    EXPECT_EQ(loaded.textures[t].rgba, original.textures[t].rgba) << t;  // PNG is lossless
}

}  // namespace
}  // namespace orate::avatar
