#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

#include "motion_test_support.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/bone_map.hpp"

namespace orate::motion {
namespace {

Skeleton skeleton_named(const std::vector<std::pair<std::string, std::string>>& joints) {
  Skeleton s;
  for (const auto& [name, parent] : joints)
    s.add_joint({.name = name, .parent = parent.empty() ? -1 : s.index_of(parent)});
  return s;
}

TEST(BoneMap, DetectsMixamoWithAndWithoutNamespace) {
  for (const std::string prefix : {"", "mixamorig:", "mixamorig1:"}) {
    const Skeleton s = test::make_mixamo_skeleton(prefix);
    const BoneMap map = map_bones(s);
    ASSERT_TRUE(map.rig.has_value());
    EXPECT_EQ(*map.rig, Rig::mixamo) << prefix;
    EXPECT_EQ(s.joint(map.require(Bone::left_upper_arm)).name, prefix + "LeftArm");
    EXPECT_EQ(s.joint(map.require(Bone::right_little_distal)).name, prefix + "RightHandPinky3");
    EXPECT_EQ(s.joint(map.require(Bone::upper_chest)).name, prefix + "Spine2");
    EXPECT_EQ(map.mapped_count(), kBoneCount);
    EXPECT_EQ(map.bone_of(map.require(Bone::head)), Bone::head);
  }
}

TEST(BoneMap, DetectsZeggsBandaiCmuAndVrm) {
  const Skeleton zeggs = skeleton_named(
      {{"Hips", ""}, {"Spine", "Hips"}, {"Spine1", "Spine"}, {"Spine2", "Spine1"},
       {"Spine3", "Spine2"}, {"Neck", "Spine3"}, {"Neck1", "Neck"}, {"Head", "Neck1"},
       {"LeftShoulder", "Spine3"}, {"LeftArm", "LeftShoulder"}, {"LeftForeArm", "LeftArm"},
       {"LeftHand", "LeftForeArm"}, {"RightShoulder", "Spine3"}, {"RightArm", "RightShoulder"},
       {"RightForeArm", "RightArm"}, {"RightHand", "RightForeArm"}, {"LeftUpLeg", "Hips"},
       {"LeftLeg", "LeftUpLeg"}, {"LeftFoot", "LeftLeg"}, {"RightUpLeg", "Hips"},
       {"RightLeg", "RightUpLeg"}, {"RightFoot", "RightLeg"}});
  const BoneMap zeggs_map = map_bones(zeggs);
  EXPECT_EQ(zeggs_map.rig, Rig::zeggs);
  EXPECT_EQ(zeggs.joint(zeggs_map.require(Bone::chest)).name, "Spine2");
  EXPECT_EQ(zeggs.joint(zeggs_map.require(Bone::upper_chest)).name, "Spine3");

  const BoneMap bandai = map_bones(test::make_bandai_like_skeleton().skeleton);
  EXPECT_EQ(bandai.rig, Rig::bandai);
  EXPECT_EQ(bandai.mapped_count(), 21);  // all but fingers and upper chest

  const Skeleton cmu = skeleton_named(
      {{"root", ""}, {"lowerback", "root"}, {"upperback", "lowerback"}, {"thorax", "upperback"},
       {"lowerneck", "thorax"}, {"upperneck", "lowerneck"}, {"head", "upperneck"},
       {"lclavicle", "thorax"}, {"lhumerus", "lclavicle"}, {"lradius", "lhumerus"},
       {"lwrist", "lradius"}, {"rclavicle", "thorax"}, {"rhumerus", "rclavicle"},
       {"rradius", "rhumerus"}, {"rwrist", "rradius"}, {"lfemur", "root"}, {"ltibia", "lfemur"},
       {"lfoot", "ltibia"}, {"ltoes", "lfoot"}, {"rfemur", "root"}, {"rtibia", "rfemur"},
       {"rfoot", "rtibia"}, {"rtoes", "rfoot"}});
  const BoneMap cmu_map = map_bones(cmu);
  EXPECT_EQ(cmu_map.rig, Rig::cmu);
  EXPECT_EQ(cmu.joint(cmu_map.require(Bone::left_hand)).name, "lwrist");

  const Skeleton vroid = skeleton_named(
      {{"J_Bip_C_Hips", ""}, {"J_Bip_C_Spine", "J_Bip_C_Hips"}, {"J_Bip_C_Chest", "J_Bip_C_Spine"},
       {"J_Bip_C_Neck", "J_Bip_C_Chest"}, {"J_Bip_C_Head", "J_Bip_C_Neck"},
       {"J_Bip_L_UpperArm", "J_Bip_C_Chest"}, {"J_Bip_L_LowerArm", "J_Bip_L_UpperArm"},
       {"J_Bip_L_Hand", "J_Bip_L_LowerArm"}, {"J_Bip_R_UpperArm", "J_Bip_C_Chest"},
       {"J_Bip_R_LowerArm", "J_Bip_R_UpperArm"}, {"J_Bip_R_Hand", "J_Bip_R_LowerArm"},
       {"J_Bip_L_UpperLeg", "J_Bip_C_Hips"}, {"J_Bip_L_LowerLeg", "J_Bip_L_UpperLeg"},
       {"J_Bip_L_Foot", "J_Bip_L_LowerLeg"}, {"J_Bip_R_UpperLeg", "J_Bip_C_Hips"},
       {"J_Bip_R_LowerLeg", "J_Bip_R_UpperLeg"}, {"J_Bip_R_Foot", "J_Bip_R_LowerLeg"},
       {"J_Bip_L_Index1", "J_Bip_L_Hand"}});
  const BoneMap vrm = map_bones(vroid);
  EXPECT_EQ(vrm.rig, Rig::vrm);
  EXPECT_EQ(vroid.joint(vrm.require(Bone::left_index_proximal)).name, "J_Bip_L_Index1");

  // VRM's humanoid names themselves.
  Skeleton by_vrm_names;
  for (Bone bone : all_bones()) {
    const auto parent = canonical_parent(bone);
    by_vrm_names.add_joint({.name = std::string(bone_name(bone)),
                            .parent = parent ? by_vrm_names.index_of(bone_name(*parent)) : -1});
  }
  const BoneMap vrm_names = map_bones(by_vrm_names);
  EXPECT_EQ(vrm_names.rig, Rig::vrm);
  EXPECT_EQ(vrm_names.mapped_count(), kBoneCount);
}

// A humanoid with the given names for hips, the spine chain (its last joint carries the
// shoulders and the neck), neck, head and, per side, shoulder, upper arm, forearm, hand, thigh,
// shin, foot, toes, and one index finger joint; `side` turns "{}" into the side's token.
Skeleton humanoid_named(const std::string& root, const std::string& hips,
                        const std::vector<std::string>& spine, const std::string& neck,
                        const std::string& head, const std::array<std::string, 9>& limb,
                        const std::array<std::string, 2>& sides) {
  std::vector<std::pair<std::string, std::string>> joints;
  if (!root.empty()) joints.push_back({root, ""});
  joints.push_back({hips, root});
  std::string parent = hips;
  for (const auto& name : spine) {
    joints.push_back({name, parent});
    parent = name;
  }
  const std::string top = parent;
  joints.push_back({neck, top});
  joints.push_back({head, neck});
  const auto with = [](std::string pattern, const std::string& side) {
    pattern.replace(pattern.find("{}"), 2, side);
    return pattern;
  };
  for (const auto& side : sides) {
    std::string above = top;
    for (std::size_t k = 0; k < 4; ++k) {
      joints.push_back({with(limb[k], side), above});
      above = with(limb[k], side);
    }
    joints.push_back({with(limb[8], side), above});  // index finger on the hand
    above = hips;
    for (std::size_t k = 4; k < 8; ++k) {
      joints.push_back({with(limb[k], side), above});
      above = with(limb[k], side);
    }
  }
  return skeleton_named(joints);
}

TEST(BoneMap, DetectsCharacterCreatorUnrealHumanIkAndRokoko) {
  struct Case {
    Skeleton skeleton;
    Rig rig;
    std::string upper_arm, chest, toes, index;
  };
  const std::vector<Case> cases = {
      {humanoid_named("CC_Base_BoneRoot", "CC_Base_Hip", {"CC_Base_Waist", "CC_Base_Spine01", "CC_Base_Spine02"},
                      "CC_Base_NeckTwist01", "CC_Base_Head",
                      {"CC_Base_{}_Clavicle", "CC_Base_{}_Upperarm", "CC_Base_{}_Forearm", "CC_Base_{}_Hand",
                       "CC_Base_{}_Thigh", "CC_Base_{}_Calf", "CC_Base_{}_Foot", "CC_Base_{}_ToeBase",
                       "CC_Base_{}_Index1"},
                      {"L", "R"}),
       Rig::character_creator, "CC_Base_L_Upperarm", "CC_Base_Spine01", "CC_Base_L_ToeBase", "CC_Base_L_Index1"},
      {humanoid_named("root", "pelvis", {"spine_01", "spine_02", "spine_03", "spine_04", "spine_05"}, "neck_01",
                      "head",
                      {"clavicle_{}", "upperarm_{}", "lowerarm_{}", "hand_{}", "thigh_{}", "calf_{}", "foot_{}",
                       "ball_{}", "index_01_{}"},
                      {"l", "r"}),
       Rig::unreal, "upperarm_l", "spine_02", "ball_l", "index_01_l"},
      {humanoid_named("", "Character1_Hips", {"Character1_Spine", "Character1_Spine1", "Character1_Spine2"},
                      "Character1_Neck", "Character1_Head",
                      {"Character1_{}Shoulder", "Character1_{}Arm", "Character1_{}ForeArm", "Character1_{}Hand",
                       "Character1_{}UpLeg", "Character1_{}Leg", "Character1_{}Foot", "Character1_{}ToeBase",
                       "Character1_{}HandIndex1"},
                      {"Left", "Right"}),
       Rig::humanik, "Character1_LeftArm", "Character1_Spine1", "Character1_LeftToeBase",
       "Character1_LeftHandIndex1"},
      {humanoid_named("", "Hips", {"Spine1", "Spine2", "Spine3", "Spine4"}, "Neck", "Head",
                      {"{}Shoulder", "{}Arm", "{}ForeArm", "{}Hand", "{}Thigh", "{}Shin", "{}Foot", "{}Toe",
                       "{}Finger2Proximal"},
                      {"Left", "Right"}),
       Rig::rokoko, "LeftArm", "Spine2", "LeftToe", "LeftFinger2Proximal"},
  };
  for (const Case& c : cases) {
    const BoneMap map = map_bones(c.skeleton);
    ASSERT_TRUE(map.rig.has_value());
    EXPECT_EQ(rig_name(*map.rig), rig_name(c.rig));
    EXPECT_EQ(c.skeleton.joint(map.require(Bone::left_upper_arm)).name, c.upper_arm);
    EXPECT_EQ(c.skeleton.joint(map.require(Bone::chest)).name, c.chest);
    EXPECT_EQ(c.skeleton.joint(map.require(Bone::left_toes)).name, c.toes);
    EXPECT_EQ(c.skeleton.joint(map.require(Bone::left_index_proximal)).name, c.index);
    EXPECT_TRUE(missing_required_bones(map).empty()) << rig_name(c.rig);
  }
}

TEST(BoneMap, NotAHumanoidListsWhatIsMissing) {
  const Skeleton s = skeleton_named({{"Hips", ""}, {"Spine", "Hips"}, {"Head", "Spine"}});
  try {
    map_bones(s, "robot.bvh");
    FAIL() << "no error";
  } catch (const orate::Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("robot.bvh: not a humanoid"), std::string::npos) << message;
    EXPECT_NE(message.find("leftUpperArm"), std::string::npos) << message;
  }
  const BoneMap partial = map_bones(s, Rig::mixamo);
  EXPECT_EQ(partial.mapped_count(), 3);
  EXPECT_THROW(partial.require(Bone::left_hand), orate::Error);
  EXPECT_EQ(missing_required_bones(partial).size(), required_bones().size() - 3);
}

TEST(BoneMap, CanonicalStructure) {
  EXPECT_EQ(canonical_parent(Bone::hips), std::nullopt);
  EXPECT_EQ(canonical_parent(Bone::left_hand), Bone::left_lower_arm);
  EXPECT_EQ(canonical_parent(Bone::right_index_distal), Bone::right_index_intermediate);
  EXPECT_EQ(canonical_parent(Bone::left_thumb_metacarpal), Bone::left_hand);
  EXPECT_EQ(canonical_parent(Bone::right_toes), Bone::right_foot);
  EXPECT_EQ(mirrored(Bone::left_hand), Bone::right_hand);
  EXPECT_EQ(mirrored(Bone::right_little_distal), Bone::left_little_distal);
  EXPECT_EQ(mirrored(Bone::right_toes), Bone::left_toes);
  EXPECT_EQ(mirrored(Bone::neck), Bone::neck);
  for (Bone bone : all_bones()) {
    EXPECT_EQ(parse_bone_name(bone_name(bone)), bone);
    EXPECT_EQ(mirrored(mirrored(bone)), bone);
    if (auto parent = canonical_parent(bone)) {
      EXPECT_LT(static_cast<int>(*parent), static_cast<int>(bone));
    }
  }
  EXPECT_EQ(salient_bones().size(), 9u);
  EXPECT_EQ(rig_joint_names(Rig::bandai, Bone::left_lower_arm)[0], "LowerArm_L");
  EXPECT_TRUE(rig_joint_names(Rig::bandai, Bone::left_index_proximal).empty());
}

}  // namespace
}  // namespace orate::motion
