// Bad input: each case is one orate::Error whose message names the file and the fault.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "glb_builder.hpp"
#include "orate/avatar/avatar.hpp"
#include "orate/core/error.hpp"
#include "test_data.hpp"

namespace orate::avatar {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string load_error(const std::vector<std::uint8_t>& bytes, const std::string& name = "bad.glb") {
  try {
    load_avatar_from_memory(bytes, name);
  } catch (const orate::Error& e) {
    return e.what();
  }
  return "(loaded without error)";
}

struct BadCase {
  std::string label;
  std::vector<std::uint8_t> bytes;
  std::string expected;
};

std::vector<std::uint8_t> edited(void (*edit)(test::GlbBuilder&)) {
  auto glb = test::skinned_triangle();
  edit(glb);
  return glb.bytes();
}

std::vector<BadCase> bad_cases() {
  auto good = test::skinned_triangle().bytes();
  std::vector<BadCase> cases;
  cases.push_back({"truncated", {good.begin(), good.begin() + static_cast<std::ptrdiff_t>(good.size() / 2)},
                   "truncated GLB: header says"});
  cases.push_back({"header only", {good.begin(), good.begin() + 14}, "truncated GLB"});
  cases.push_back({"not glTF", {'P', 'K', 3, 4, 0, 0, 0, 0}, "not a glTF or GLB file"});
  cases.push_back({"empty", {}, "not a glTF or GLB file"});
  auto version = good;
  version[4] = 1;
  cases.push_back({"glTF 1.0", version, "GLB version 1 is not supported"});
  auto broken_json = good;
  broken_json[21] = '#';
  cases.push_back({"broken JSON", broken_json, "invalid glTF JSON"});
  cases.push_back({"unsupported required extension", edited([](test::GlbBuilder& g) {
                     g.json["extensionsUsed"] = {"KHR_draco_mesh_compression"};
                     g.json["extensionsRequired"] = {"KHR_draco_mesh_compression"};
                   }),
                   "requires glTF extension KHR_draco_mesh_compression, which orate does not support"});
  cases.push_back({"undecodable texture", edited([](test::GlbBuilder& g) {
                     std::vector<std::uint8_t> junk = {0x89, 'P', 'N', 'G', 1, 2, 3, 4, 5, 6, 7, 8};
                     int view = g.add_view(junk);
                     g.push("images", {{"name", "skin_diffuse"}, {"bufferView", view},
                                       {"mimeType", "image/png"}});
                     g.push("textures", {{"source", 0}});
                   }),
                   "image 0 ('skin_diffuse', image/png) cannot be decoded"});
  cases.push_back({"accessor past its view", edited([](test::GlbBuilder& g) {
                     g.json["accessors"][0]["count"] = 1000;
                   }),
                   "overrun bufferView"});
  cases.push_back({"index beyond vertices", edited([](test::GlbBuilder& g) {
                     std::vector<std::uint16_t> indices = {0, 1, 7};
                     g.json["meshes"][0]["primitives"][0]["indices"] =
                         g.add_accessor(g.add_view(indices), test::kUnsignedShort, 3, "SCALAR");
                   }),
                   "index 7 is beyond its 3 vertices"});
  cases.push_back({"joint beyond skin", edited([](test::GlbBuilder& g) {
                     std::vector<std::uint8_t> joints = {5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
                     g.json["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] =
                         g.add_accessor(g.add_view(joints), test::kUnsignedByte, 3, "VEC4");
                   }),
                   "JOINTS_0 value 5 is beyond the skin's 2 joints"});
  cases.push_back({"VRM bone on missing node", edited([](test::GlbBuilder& g) {
                     g.json["extensions"]["VRMC_vrm"] = {
                         {"humanoid", {{"humanBones", {{"hips", {{"node", 42}}}}}}}};
                   }),
                   "humanoid bone 'hips' names node 42, which does not exist"});
  return cases;
}

TEST(AvatarErrors, EachBadFileIsOneClearError) {
  for (const auto& c : bad_cases()) {
    SCOPED_TRACE(c.label);
    auto message = load_error(c.bytes, "avatars/bad.glb");
    EXPECT_THAT(message, AllOf(HasSubstr("avatars/bad.glb: "), HasSubstr(c.expected)));
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line";
  }
}

TEST(AvatarErrors, MissingFileNamesThePath) {
  auto dir = orate::test::temp_dir("avatar-errors");
  auto path = dir / "nowhere.glb";
  try {
    load_avatar(path);
    FAIL() << "loaded a missing file";
  } catch (const orate::Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr(path.string()), HasSubstr("no such file")));
  }
}

TEST(AvatarErrors, FileOnDiskIsReadAndNamed) {
  auto dir = orate::test::temp_dir("avatar-errors-disk");
  auto path = dir / "triangle.glb";
  test::skinned_triangle().write(path);
  auto avatar = load_avatar(path);
  EXPECT_EQ(avatar.source, path.string());
  EXPECT_EQ(avatar.meshes.size(), 1u);
}

TEST(AvatarErrors, NoSkinLoadsButIsNotAnimatable) {
  auto bytes = test::skinned_triangle({"jawOpen"}, false).bytes();
  auto avatar = load_avatar_from_memory(bytes, "rigid.glb");
  EXPECT_TRUE(avatar.skins.empty());
  EXPECT_EQ(avatar.meshes[0].skin, -1);
  try {
    require_skinned(avatar);
    FAIL() << "a rigid avatar passed require_skinned";
  } catch (const orate::Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("rigid.glb: has no skin")));
  }
}

TEST(AvatarErrors, NoHumanoidBones) {
  auto glb = test::skinned_triangle();
  glb.json["nodes"][1]["name"] = "bone_a";
  glb.json["nodes"][2]["name"] = "bone_b";
  auto bytes = glb.bytes();
  auto avatar = load_avatar_from_memory(bytes, "robot.glb");
  EXPECT_EQ(avatar.humanoid.mapped_count(), 0);
  EXPECT_NO_THROW(require_skinned(avatar));
  try {
    require_humanoid(avatar);
    FAIL() << "an avatar without humanoid bones passed require_humanoid";
  } catch (const orate::Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("robot.glb: no humanoid bones"), HasSubstr("hips")));
  }
}

TEST(AvatarErrors, IncompleteHumanoidListsMissingBones) {
  auto bytes = test::skinned_triangle().bytes();
  auto avatar = load_avatar_from_memory(bytes, "half.glb");
  try {
    require_humanoid(avatar);
    FAIL();
  } catch (const orate::Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("half.glb: humanoid skeleton is incomplete"),
                                HasSubstr("head")));
  }
}

}  // namespace
}  // namespace orate::avatar
