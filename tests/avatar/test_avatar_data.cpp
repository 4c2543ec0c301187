// The Ready Player Me avatar of the shared data (../shared/data/avatars/brunette-t.glb).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "orate/avatar/face_mapping.hpp"
#include "orate/avatar/info.hpp"
#include "test_data.hpp"

namespace orate::avatar {
namespace {

// The README's figures for this file.
constexpr std::size_t kMeshes = 10, kJoints = 67, kTargetNames = 67, kVisemes = 15;
// A standing adult, in metres.
constexpr float kMinHeight = 1.5f, kMaxHeight = 2.0f;

class Brunette : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto path = orate::test::data_file("avatars/brunette-t.glb");
    if (!path.empty()) avatar_ = new Avatar(load_avatar(path));
  }
  static void TearDownTestSuite() {
    delete avatar_;
    avatar_ = nullptr;
  }
  void SetUp() override {
    if (!avatar_) GTEST_SKIP() << "shared data not available";
  }
  static Avatar* avatar_;
};
Avatar* Brunette::avatar_ = nullptr;

TEST_F(Brunette, MeshesSkinAndTargets) {
  const auto& a = *avatar_;
  EXPECT_EQ(a.meshes.size(), kMeshes);
  ASSERT_EQ(a.skins.size(), 1u);
  EXPECT_EQ(a.skins[0].joints.size(), kJoints);
  EXPECT_EQ(a.morph_target_names().size(), kTargetNames);
  EXPECT_EQ(a.morph_targets_named("jawOpen").size(), 4u);  // head, teeth, two eyes
  EXPECT_NO_THROW(require_skinned(a));
  EXPECT_NO_THROW(require_humanoid(a));
  for (const auto& mesh : a.meshes) EXPECT_EQ(mesh.skin, 0) << mesh.name;
}

TEST_F(Brunette, HumanoidFromMixamoNames) {
  const auto& h = avatar_->humanoid;
  EXPECT_EQ(h.source, Humanoid::Source::names);
  EXPECT_TRUE(h.missing_required().empty());
  EXPECT_EQ(avatar_->nodes[static_cast<std::size_t>(h.require(motion::Bone::left_hand))].name, "LeftHand");
  EXPECT_EQ(avatar_->nodes[static_cast<std::size_t>(h.require(motion::Bone::head))].name, "Head");
  ASSERT_GE(h.left_eye, 0);
  EXPECT_EQ(avatar_->nodes[static_cast<std::size_t>(h.left_eye)].name, "LeftEye");
}

TEST_F(Brunette, ArkitAndVisemesPresent) {
  auto report = describe(*avatar_);
  EXPECT_TRUE(report.missing_arkit.empty()) << ::testing::PrintToString(report.missing_arkit);
  EXPECT_EQ(report.present_visemes.size(), kVisemes);
  auto mapping = face_mapping(*avatar_);
  EXPECT_EQ(mapping.direct_channels.size(), static_cast<std::size_t>(face::kBlendShapeCount));
  // Every viseme reads ARKit channels the avatar has, so none is driven a second time.
  EXPECT_EQ(mapping.unmapped.size(), kVisemes);
}

TEST_F(Brunette, TexturesDecodedAndBoundsInMetres) {
  const auto& a = *avatar_;
  ASSERT_FALSE(a.textures.empty());
  for (const auto& t : a.textures) {
    EXPECT_GT(t.width, 0) << t.name;
    EXPECT_EQ(t.rgba.size(), static_cast<std::size_t>(t.width) * static_cast<std::size_t>(t.height) * 4)
        << t.name;
  }
  int textured = 0;
  for (const auto& m : a.materials) textured += m.base_color_texture >= 0 ? 1 : 0;
  EXPECT_GT(textured, 0);
  auto bounds = a.rest_bounds();
  EXPECT_GT(bounds.size().y(), kMinHeight);
  EXPECT_LT(bounds.size().y(), kMaxHeight);
  EXPECT_NEAR(bounds.min.y(), 0.0f, 0.05f);  // feet on the floor
  auto text = format_report(a, describe(a));
  EXPECT_THAT(text, ::testing::HasSubstr("ARKit-52: 52 of 52 present"));
}

}  // namespace
}  // namespace orate::avatar
