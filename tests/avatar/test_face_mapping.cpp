// face_mapping: ARKit channels onto ARKit-named, Oculus viseme and VRM expression targets.
#include <gtest/gtest.h>

#include "glb_builder.hpp"
#include "orate/avatar/face_mapping.hpp"

namespace orate::avatar {
namespace {

using face::BlendShape;
constexpr float kTolerance = 1e-6f;

Avatar with_targets(std::vector<std::string> names) {
  auto bytes = test::skinned_triangle(std::move(names)).bytes();
  return load_avatar_from_memory(bytes, "faces.glb");
}

std::array<float, face::kBlendShapeCount> frame(std::initializer_list<std::pair<BlendShape, float>> values) {
  std::array<float, face::kBlendShapeCount> arkit{};
  for (auto [shape, value] : values) arkit[static_cast<std::size_t>(face::index(shape))] = value;
  return arkit;
}

const TargetDrive* drive_of(const FaceMapping& mapping, std::string_view name) {
  for (const auto& drive : mapping.targets)
    if (drive.target == name) return &drive;
  return nullptr;
}

TEST(FaceMapping, TablesCoverEveryListedName) {
  EXPECT_EQ(oculus_viseme_names().size(), 15u);
  for (auto name : oculus_viseme_names())
    if (name != "viseme_sil") {
      EXPECT_FALSE(viseme_from_arkit(name).empty()) << name;
    }
  EXPECT_TRUE(viseme_from_arkit("viseme_sil").empty());  // the rest shape
  for (std::string_view name : {"aa", "ih", "ou", "ee", "oh", "blink", "happy", "angry", "sad",
                                "relaxed", "surprised"})
    EXPECT_FALSE(vrm_expression_from_arkit(name).empty()) << name;
  EXPECT_TRUE(viseme_from_arkit("nonsense").empty());
}

TEST(FaceMapping, ArkitTargetsAreDrivenDirectly) {
  auto mapping = face_mapping(with_targets({"jawOpen", "EyeBlinkLeft"}));
  ASSERT_EQ(mapping.targets.size(), 2u);
  EXPECT_EQ(mapping.targets[0].kind, DriveKind::arkit);
  EXPECT_NEAR(mapping.targets[0].evaluate(frame({{BlendShape::jawOpen, 0.7f}})), 0.7f, kTolerance);
  EXPECT_NEAR(mapping.targets[1].evaluate(frame({{BlendShape::eyeBlinkLeft, 0.4f}})), 0.4f, kTolerance);
  EXPECT_EQ(mapping.direct_channels.size(), 2u);
}

TEST(FaceMapping, VisemesWhenArkitIsAbsent) {
  auto mapping = face_mapping(with_targets({"viseme_aa", "viseme_PP", "viseme_O", "viseme_sil"}));
  const auto* aa = drive_of(mapping, "viseme_aa");
  ASSERT_NE(aa, nullptr);
  EXPECT_EQ(aa->kind, DriveKind::viseme);
  EXPECT_NEAR(aa->evaluate(frame({{BlendShape::jawOpen, 1.0f}})), 1.0f, kTolerance);
  // An open but funnelled mouth is "O", not "aa".
  auto funnel = frame({{BlendShape::jawOpen, 0.5f}, {BlendShape::mouthFunnel, 1.0f}});
  EXPECT_NEAR(aa->evaluate(funnel), 0.0f, kTolerance);
  EXPECT_GT(drive_of(mapping, "viseme_O")->evaluate(funnel), 0.9f);
  EXPECT_NEAR(drive_of(mapping, "viseme_PP")->evaluate(frame({{BlendShape::mouthClose, 1.0f}})), 1.0f,
              kTolerance);
  EXPECT_EQ(mapping.unmapped, (std::vector<std::string>{"viseme_sil"}));
}

TEST(FaceMapping, VisemesAreNotDoubledWhenArkitIsPresent) {
  auto mapping = face_mapping(with_targets({"jawOpen", "viseme_aa", "viseme_TH"}));
  EXPECT_EQ(drive_of(mapping, "viseme_aa"), nullptr);  // reads jawOpen, which the avatar has
  ASSERT_NE(drive_of(mapping, "viseme_TH"), nullptr);  // tongueOut is absent
  EXPECT_EQ(mapping.unmapped, (std::vector<std::string>{"viseme_aa"}));
}

TEST(FaceMapping, VrmExpressionsThroughTheirBinds) {
  auto glb = test::skinned_triangle({"Fcl_MTH_A", "Fcl_EYE_Close"});
  glb.json["extensions"]["VRM"] = {
      {"blendShapeMaster",
       {{"blendShapeGroups",
         {{{"presetName", "a"}, {"binds", {{{"mesh", 0}, {"index", 0}, {"weight", 100}}}}},
          {{"presetName", "blink"}, {"binds", {{{"mesh", 0}, {"index", 1}, {"weight", 50}}}}}}}}}};
  auto bytes = glb.bytes();
  auto mapping = face_mapping(load_avatar_from_memory(bytes, "vrm.glb"));
  const auto* mouth = drive_of(mapping, "Fcl_MTH_A");
  ASSERT_NE(mouth, nullptr);
  EXPECT_EQ(mouth->kind, DriveKind::vrm_expression);
  EXPECT_NEAR(mouth->evaluate(frame({{BlendShape::jawOpen, 0.8f}})), 0.8f, kTolerance);
  const auto* eyes = drive_of(mapping, "Fcl_EYE_Close");
  ASSERT_NE(eyes, nullptr);
  // blink = 0.5 left + 0.5 right, bound at 50%.
  EXPECT_NEAR(eyes->evaluate(frame({{BlendShape::eyeBlinkLeft, 1.0f}, {BlendShape::eyeBlinkRight, 1.0f}})),
              0.5f, kTolerance);
}

TEST(FaceMapping, VrmNamedTargetsWithoutTheExtension) {
  auto mapping = face_mapping(with_targets({"blink", "happy"}));
  const auto* happy = drive_of(mapping, "happy");
  ASSERT_NE(happy, nullptr);
  EXPECT_NEAR(happy->evaluate(frame({{BlendShape::mouthSmileLeft, 1.0f}, {BlendShape::mouthSmileRight, 1.0f}})),
              0.8f, kTolerance);
  EXPECT_NEAR(happy->evaluate(frame({})), 0.0f, kTolerance);
}

}  // namespace
}  // namespace orate::avatar
