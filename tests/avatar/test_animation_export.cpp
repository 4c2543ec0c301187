// The avatar's skeleton and the animated GLB export on small hand-built avatars.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>

#include "glb_builder.hpp"
#include "orate/avatar/animation_export.hpp"
#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/motion/skeleton.hpp"
#include "test_data.hpp"

namespace orate::avatar {
namespace {

using ::testing::HasSubstr;

constexpr float kExact = 1e-6f;

using orate::test::error_of;

Avatar written(const test::GlbBuilder& glb, const std::filesystem::path& path) {
  glb.write(path);
  return load_avatar(path);
}

// The JSON chunk and the BIN chunk of a GLB file.
std::pair<nlohmann::json, std::string> chunks(const std::filesystem::path& file) {
  const std::string bytes = read_text_file(file, std::size_t{1} << 26);
  std::uint32_t json_length = 0, bin_length = 0;
  std::memcpy(&json_length, bytes.data() + 12, 4);
  std::memcpy(&bin_length, bytes.data() + 20 + json_length, 4);
  return {nlohmann::json::parse(bytes.substr(20, json_length)),
          bytes.substr(28 + json_length, bin_length)};
}

TEST(AvatarSkeleton, NodesParentsFirstWithTheArmaturesScale) {
  auto glb = test::skinned_triangle();
  // A centimetre armature: the root scales everything below it by 0.01.
  glb.json["nodes"][0]["scale"] = {0.01, 0.01, 0.01};
  glb.json["nodes"][1]["translation"] = {0, 100, 0};
  glb.json["nodes"][2]["translation"] = {0, 20, 0};
  const auto dir = orate::test::temp_dir("avatar-skeleton");
  const Avatar avatar = written(glb, dir / "cm.glb");
  const AvatarSkeleton rig = avatar_skeleton(avatar);
  ASSERT_EQ(rig.skeleton.size(), 3);  // Armature, Hips, Spine: the mesh node is no joint
  EXPECT_EQ(rig.node_of_joint, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(rig.skeleton.joint(1).parent, 0);
  EXPECT_NEAR(rig.skeleton.joint(1).offset.y(), 1.0, kExact);   // metres, as the world has it
  EXPECT_NEAR(rig.skeleton.joint(2).offset.y(), 0.2, kExact);
  EXPECT_NEAR(rig.parent_scale[1], 0.01f, kExact);
  EXPECT_NEAR(rig.parent_scale[0], 1.0f, kExact);
  EXPECT_EQ(rig.bones.find(motion::Bone::hips), 1);
  const auto world = motion::forward_kinematics(rig.skeleton, rig.rest);
  const auto rest = avatar.rest_world_transforms();
  for (int j = 0; j < 3; ++j)
    EXPECT_LT((world[static_cast<std::size_t>(j)].position.cast<float>() -
               rest[static_cast<std::size_t>(rig.node_of_joint[static_cast<std::size_t>(j)])].translation())
                  .norm(),
              kExact);

  auto bare = test::skinned_triangle();
  for (int n = 0; n < 3; ++n) bare.json["nodes"][n]["name"] = "part" + std::to_string(n);
  EXPECT_THAT(error_of([&] { avatar_skeleton(written(bare, dir / "bare.glb")); }),
              HasSubstr("no humanoid bones"));
}

TEST(AnimatedGlb, KeepsTheAvatarAndAddsOneAnimation) {
  auto glb = test::skinned_triangle();
  // The hips given as a matrix (translation (0, 1, 0), 90 degrees about Y): animated nodes must
  // be TRS in glTF.
  glb.json["nodes"][1].erase("translation");
  glb.json["nodes"][1]["matrix"] = {0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1};
  const auto dir = orate::test::temp_dir("animated-glb");
  const Avatar avatar = written(glb, dir / "matrix.glb");
  const auto [source_json, source_bin] = chunks(avatar.source);

  AvatarAnimation animation;
  animation.fps = 25.0;
  animation.frames = 3;
  NodeTrack hips;
  hips.node = 1;
  for (int f = 0; f < 3; ++f) {
    hips.rotations.push_back(Quat(Eigen::AngleAxisf(0.1f * static_cast<float>(f), Vec3::UnitY())));
    hips.translations.push_back(Vec3(0.0f, 1.0f, 0.01f * static_cast<float>(f)));
  }
  animation.nodes.push_back(hips);
  animation.weights.push_back({3, 2, {0.0f, 0.0f, 0.5f, 0.25f, 1.0f, 0.5f}});
  const auto out = dir / "animated.glb";
  write_animated_glb(avatar, animation, out);

  const auto [json, bin] = chunks(out);
  // Everything the avatar had is still there, its binary data first and unchanged.
  EXPECT_EQ(bin.substr(0, source_bin.size()), source_bin);
  EXPECT_EQ(json["meshes"], source_json["meshes"]);
  EXPECT_EQ(json["skins"], source_json["skins"]);
  EXPECT_EQ(json["buffers"][0]["byteLength"].get<std::size_t>(), bin.size());
  // The matrix node became the same transform as TRS.
  const auto& node = json["nodes"][1];
  EXPECT_FALSE(node.contains("matrix"));
  EXPECT_NEAR(node["translation"][1].get<double>(), 1.0, kExact);
  EXPECT_NEAR(std::abs(node["rotation"][1].get<double>()), std::sqrt(0.5), 1e-6);
  // One animation: rotation, translation and weights channels, LINEAR, times 0, 0.04, 0.08.
  ASSERT_EQ(json["animations"].size(), 1u);
  const auto& a = json["animations"][0];
  EXPECT_EQ(a["name"], "orate");
  ASSERT_EQ(a["channels"].size(), 3u);
  EXPECT_EQ(a["channels"][0]["target"]["path"], "rotation");
  EXPECT_EQ(a["channels"][1]["target"]["path"], "translation");
  EXPECT_EQ(a["channels"][2]["target"], (nlohmann::json{{"node", 3}, {"path", "weights"}}));
  const auto& times = json["accessors"][a["samplers"][0]["input"].get<std::size_t>()];
  EXPECT_EQ(times["count"], 3);
  EXPECT_NEAR(times["max"][0].get<double>(), 0.08, 1e-6);
  const auto& weights = json["accessors"][a["samplers"][2]["output"].get<std::size_t>()];
  EXPECT_EQ(weights["count"], 6);
  // The export loads again as the same avatar.
  const Avatar back = load_avatar(out);
  EXPECT_EQ(back.nodes.size(), avatar.nodes.size());
  EXPECT_EQ(back.meshes[0].target_names, avatar.meshes[0].target_names);
}

TEST(AnimatedGlb, BadInputIsAClearErrorAndLeavesNoFile) {
  const auto dir = orate::test::temp_dir("animated-glb-errors");
  const Avatar avatar = written(test::skinned_triangle(), dir / "plain.glb");
  const auto error = [&](const AvatarAnimation& a) {
    return error_of([&] { write_animated_glb(avatar, a, dir / "bad.glb"); });
  };
  AvatarAnimation a;
  a.frames = 2;
  a.weights.push_back({3, 2, {0, 0, 0, 0}});
  AvatarAnimation bad = a;
  bad.weights[0].node = 1;  // the hips carry no mesh
  EXPECT_THAT(error(bad), HasSubstr("has 2 targets, its mesh 0"));
  bad = a;
  bad.weights[0].weights.pop_back();
  EXPECT_THAT(error(bad), HasSubstr("3 values for 2 frames x 2 targets"));
  bad = a;
  bad.frames = 0;
  EXPECT_THAT(error(bad), HasSubstr("0 frames"));
  bad = a;
  bad.nodes.push_back({9, {Quat::Identity(), Quat::Identity()}, {}});
  EXPECT_THAT(error(bad), HasSubstr("names node 9"));
  bad = a;
  bad.nodes.push_back({1, {}, {Vec3::Zero(), Vec3(INFINITY, 0, 0)}});
  EXPECT_THAT(error(bad), HasSubstr("non-finite"));
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.glb"));
  // An external-buffer avatar cannot be copied into one file.
  auto external = test::skinned_triangle();
  external.json["buffers"] = {{{"uri", "avatar.bin"}, {"byteLength", 4}}};
  Avatar outside = avatar;
  outside.source = (dir / "external.glb").string();
  external.write(outside.source);
  EXPECT_THAT(error_of([&] { write_animated_glb(outside, a, dir / "bad.glb"); }),
              HasSubstr("external file ('avatar.bin')"));
}

}  // namespace
}  // namespace orate::avatar
