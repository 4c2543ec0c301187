#include "orate/motion/bone_map.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <deque>
#include <fstream>
#include <string>
#include <unordered_map>

#include "orate/core/error.hpp"

namespace orate::motion {

namespace {

using enum Bone;

constexpr std::array<std::string_view, kBoneCount> kBoneNames = {
    "hips",
    "spine",
    "chest",
    "upperChest",
    "neck",
    "head",
    "leftShoulder",
    "leftUpperArm",
    "leftLowerArm",
    "leftHand",
    "rightShoulder",
    "rightUpperArm",
    "rightLowerArm",
    "rightHand",
    "leftUpperLeg",
    "leftLowerLeg",
    "leftFoot",
    "leftToes",
    "rightUpperLeg",
    "rightLowerLeg",
    "rightFoot",
    "rightToes",
    "leftThumbMetacarpal",
    "leftThumbProximal",
    "leftThumbDistal",
    "leftIndexProximal",
    "leftIndexIntermediate",
    "leftIndexDistal",
    "leftMiddleProximal",
    "leftMiddleIntermediate",
    "leftMiddleDistal",
    "leftRingProximal",
    "leftRingIntermediate",
    "leftRingDistal",
    "leftLittleProximal",
    "leftLittleIntermediate",
    "leftLittleDistal",
    "rightThumbMetacarpal",
    "rightThumbProximal",
    "rightThumbDistal",
    "rightIndexProximal",
    "rightIndexIntermediate",
    "rightIndexDistal",
    "rightMiddleProximal",
    "rightMiddleIntermediate",
    "rightMiddleDistal",
    "rightRingProximal",
    "rightRingIntermediate",
    "rightRingDistal",
    "rightLittleProximal",
    "rightLittleIntermediate",
    "rightLittleDistal",
};

constexpr std::array<Bone, 15> kRequiredAll = {
    hips,           spine,           head,            left_upper_arm,  left_lower_arm,
    left_hand,      right_upper_arm, right_lower_arm, right_hand,      left_upper_leg,
    left_lower_leg, left_foot,       right_upper_leg, right_lower_leg, right_foot};

constexpr std::array<Bone, 9> kSalient = {head,           left_hand,      right_hand,
                                          left_lower_arm, right_lower_arm, left_lower_leg,
                                          right_lower_leg, left_foot,      right_foot};

constexpr std::array<Rig, 9> kRigs = {Rig::zeggs,  Rig::mixamo,  Rig::bandai,  Rig::cmu,   Rig::vrm,
                                      Rig::character_creator, Rig::unreal, Rig::humanik, Rig::rokoko};

Bone bone_at(int i) { return static_cast<Bone>(i); }
int index(Bone bone) { return static_cast<int>(bone); }

// Lower-case letters and digits only, after any namespace ("mixamorig:") and without Mixamo's
// prefix when it has no colon ("mixamorig_LeftArm", "mixamorig1LeftArm").
std::string normalize(std::string_view name) {
  if (auto colon = name.rfind(':'); colon != std::string_view::npos) name.remove_prefix(colon + 1);
  std::string out;
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)))
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  if (out.rfind("mixamorig", 0) == 0 && out.size() > 9) {
    std::size_t end = 9;
    while (end < out.size() && std::isdigit(static_cast<unsigned char>(out[end]))) ++end;
    if (end < out.size()) out.erase(0, end);
  }
  return out;
}

enum class Side { left, right };

struct Limbs {
  Bone shoulder, upper_arm, lower_arm, hand, upper_leg, lower_leg, foot, toes;
  std::array<Bone, 3> thumb, index, middle, ring, little;
};

Limbs limbs(Side side) {
  if (side == Side::left)
    return {left_shoulder,
            left_upper_arm,
            left_lower_arm,
            left_hand,
            left_upper_leg,
            left_lower_leg,
            left_foot,
            left_toes,
            {left_thumb_metacarpal, left_thumb_proximal, left_thumb_distal},
            {left_index_proximal, left_index_intermediate, left_index_distal},
            {left_middle_proximal, left_middle_intermediate, left_middle_distal},
            {left_ring_proximal, left_ring_intermediate, left_ring_distal},
            {left_little_proximal, left_little_intermediate, left_little_distal}};
  return {right_shoulder,
          right_upper_arm,
          right_lower_arm,
          right_hand,
          right_upper_leg,
          right_lower_leg,
          right_foot,
          right_toes,
          {right_thumb_metacarpal, right_thumb_proximal, right_thumb_distal},
          {right_index_proximal, right_index_intermediate, right_index_distal},
          {right_middle_proximal, right_middle_intermediate, right_middle_distal},
          {right_ring_proximal, right_ring_intermediate, right_ring_distal},
          {right_little_proximal, right_little_intermediate, right_little_distal}};
}

class NameTables {
 public:
  NameTables() {
    build_mixamo_like(Rig::mixamo);
    build_mixamo_like(Rig::zeggs);
    build_bandai();
    build_cmu();
    build_vrm();
    build_character_creator();
    build_unreal();
    build_humanik();
    build_rokoko();
    for (std::size_t r = 0; r < tables_.size(); ++r) {
      for (int b = 0; b < kBoneCount; ++b) {
        for (std::string_view name : tables_[r][static_cast<std::size_t>(b)])
          normalized_[r][static_cast<std::size_t>(b)].push_back(normalize(name));
      }
    }
  }

  std::span<const std::string_view> names(Rig rig, Bone bone) const {
    return tables_[static_cast<std::size_t>(rig)][static_cast<std::size_t>(index(bone))];
  }
  const std::vector<std::string>& normalized(Rig rig, Bone bone) const {
    return normalized_[static_cast<std::size_t>(rig)][static_cast<std::size_t>(index(bone))];
  }

 private:
  void add(Rig rig, Bone bone, std::initializer_list<std::string> names) {
    for (const auto& name : names) {
      storage_.push_back(name);
      tables_[static_cast<std::size_t>(rig)][static_cast<std::size_t>(index(bone))].push_back(
          storage_.back());
    }
  }

  void add_fingers(Rig rig, const Limbs& limb, const std::string& prefix,
                   std::array<const char*, 5> finger_names, const std::string& suffix = "") {
    const std::array<std::array<Bone, 3>, 5> fingers = {limb.thumb, limb.index, limb.middle,
                                                        limb.ring, limb.little};
    for (std::size_t f = 0; f < fingers.size(); ++f) {
      for (std::size_t k = 0; k < 3; ++k)
        add(rig, fingers[f][k], {prefix + finger_names[f] + std::to_string(k + 1) + suffix});
    }
  }

  // Mixamo, Ready Player Me and ZEGGS (and HumanIK, below) share the limb names; they differ in
  // the spine chain.
  void build_mixamo_like(Rig rig) {
    add(rig, hips, {"Hips"});
    add(rig, spine, {"Spine"});
    if (rig == Rig::zeggs) {
      // ZEGGS: Spine, Spine1, Spine2, Spine3, Neck, Neck1, Head. Spine1 stays unmapped (it bends
      // with its parent when retargeted) so the chest sits at the same height as Mixamo's.
      add(rig, chest, {"Spine2"});
      add(rig, upper_chest, {"Spine3"});
    } else {
      add(rig, chest, {"Spine1"});
      add(rig, upper_chest, {"Spine2"});
    }
    add(rig, neck, {"Neck"});
    add(rig, head, {"Head"});
    for (Side side : {Side::left, Side::right}) {
      const std::string s = side == Side::left ? "Left" : "Right";
      const Limbs limb = limbs(side);
      add(rig, limb.shoulder, {s + "Shoulder"});
      add(rig, limb.upper_arm, {s + "Arm"});
      add(rig, limb.lower_arm, {s + "ForeArm"});
      add(rig, limb.hand, {s + "Hand"});
      add(rig, limb.upper_leg, {s + "UpLeg"});
      add(rig, limb.lower_leg, {s + "Leg"});
      add(rig, limb.foot, {s + "Foot"});
      add(rig, limb.toes, {s + "ToeBase"});
      add_fingers(rig, limb, s + "Hand", {"Thumb", "Index", "Middle", "Ring", "Pinky"});
    }
  }

  void build_bandai() {
    const Rig rig = Rig::bandai;
    add(rig, hips, {"Hips"});
    add(rig, spine, {"Spine"});
    add(rig, chest, {"Chest"});
    add(rig, neck, {"Neck"});
    add(rig, head, {"Head"});
    for (Side side : {Side::left, Side::right}) {
      const std::string s = side == Side::left ? "_L" : "_R";
      const Limbs limb = limbs(side);
      add(rig, limb.shoulder, {"Shoulder" + s});
      add(rig, limb.upper_arm, {"UpperArm" + s});
      add(rig, limb.lower_arm, {"LowerArm" + s});
      add(rig, limb.hand, {"Hand" + s});
      add(rig, limb.upper_leg, {"UpperLeg" + s});
      add(rig, limb.lower_leg, {"LowerLeg" + s});
      add(rig, limb.foot, {"Foot" + s});
      add(rig, limb.toes, {"Toes" + s});
    }
  }

  // CMU: the widely used BVH conversions first, then the original ASF bone names.
  void build_cmu() {
    const Rig rig = Rig::cmu;
    add(rig, hips, {"Hips", "root"});
    add(rig, spine, {"LowerBack", "lowerback"});
    add(rig, chest, {"Spine", "upperback"});
    add(rig, upper_chest, {"Spine1", "thorax"});
    add(rig, neck, {"Neck", "lowerneck"});
    add(rig, head, {"Head"});
    for (Side side : {Side::left, Side::right}) {
      const std::string s = side == Side::left ? "Left" : "Right";
      const std::string a = side == Side::left ? "l" : "r";
      const Limbs limb = limbs(side);
      add(rig, limb.shoulder, {s + "Shoulder", a + "clavicle"});
      add(rig, limb.upper_arm, {s + "Arm", a + "humerus"});
      add(rig, limb.lower_arm, {s + "ForeArm", a + "radius"});
      add(rig, limb.hand, {s + "Hand", a + "wrist"});
      add(rig, limb.upper_leg, {s + "UpLeg", a + "femur"});
      add(rig, limb.lower_leg, {s + "Leg", a + "tibia"});
      add(rig, limb.foot, {s + "Foot", a + "foot"});
      add(rig, limb.toes, {s + "ToeBase", a + "toes"});
      add(rig, limb.thumb[1], {(side == Side::left ? "LThumb" : "RThumb"), a + "thumb"});
      add(rig, limb.index[0], {s + "HandIndex1", a + "fingers"});
    }
  }

  // A rig's trunk and limb names, each bone's alternatives most common first; "{}" in a limb name
  // stands for the side's token.
  struct RigNames {
    std::array<std::vector<std::string>, 6> trunk;  // hips, spine, chest, upperChest, neck, head
    std::array<std::string, 2> sides;               // the left side's token, the right's
    // shoulder, upper arm, lower arm, hand, upper leg, lower leg, foot, toes
    std::array<std::vector<std::string>, 8> limbs;
  };

  static std::string on_side(std::string pattern, const std::string& token) {
    if (const auto at = pattern.find("{}"); at != std::string::npos) pattern.replace(at, 2, token);
    return pattern;
  }

  void add_names(Rig rig, const RigNames& names) {
    for (std::size_t i = 0; i < names.trunk.size(); ++i)
      for (const auto& name : names.trunk[i]) add(rig, bone_at(static_cast<int>(i)), {name});
    for (Side side : {Side::left, Side::right}) {
      const Limbs limb = limbs(side);
      const std::array<Bone, 8> bones = {limb.shoulder,  limb.upper_arm, limb.lower_arm, limb.hand,
                                         limb.upper_leg, limb.lower_leg, limb.foot,      limb.toes};
      const std::string& token = names.sides[side == Side::left ? 0 : 1];
      for (std::size_t k = 0; k < bones.size(); ++k)
        for (const auto& pattern : names.limbs[k]) add(rig, bones[k], {on_side(pattern, token)});
    }
  }

  // MotionBuilder's HumanIK: Mixamo's names, often with the character's name and an underscore
  // ("Character1_Hips"; with a colon the namespace goes anyway).
  void build_humanik() {
    const Rig rig = Rig::humanik;
    const auto both = [](const std::string& name) {
      return std::vector<std::string>{"Character1_" + name, name};
    };
    add_names(rig, {{both("Hips"), both("Spine"), both("Spine1"), both("Spine2"), both("Neck"), both("Head")},
                    {"Left", "Right"},
                    {both("{}Shoulder"), both("{}Arm"), both("{}ForeArm"), both("{}Hand"), both("{}UpLeg"),
                     both("{}Leg"), both("{}Foot"), both("{}ToeBase")}});
    for (Side side : {Side::left, Side::right}) {
      const std::string s = side == Side::left ? "Left" : "Right";
      add_fingers(rig, limbs(side), "Character1_" + s + "Hand", {"Thumb", "Index", "Middle", "Ring", "Pinky"});
      add_fingers(rig, limbs(side), s + "Hand", {"Thumb", "Index", "Middle", "Ring", "Pinky"});
    }
  }

  // Character Creator, iClone and ActorCore (Reallusion): CC_Base_Hip, CC_Base_Waist,
  // CC_Base_Spine01, CC_Base_L_Upperarm, ... (the hip's child CC_Base_Pelvis, which carries the
  // thighs, and the twist joints stay unmapped).
  void build_character_creator() {
    const Rig rig = Rig::character_creator;
    add_names(rig, {{{{"CC_Base_Hip"}, {"CC_Base_Waist"}, {"CC_Base_Spine01"}, {"CC_Base_Spine02"},
                      {"CC_Base_NeckTwist01"}, {"CC_Base_Head"}}},
                    {"L", "R"},
                    {{{"CC_Base_{}_Clavicle"}, {"CC_Base_{}_Upperarm"}, {"CC_Base_{}_Forearm"},
                      {"CC_Base_{}_Hand"}, {"CC_Base_{}_Thigh"}, {"CC_Base_{}_Calf"}, {"CC_Base_{}_Foot"},
                      {"CC_Base_{}_ToeBase"}}}});
    for (Side side : {Side::left, Side::right})
      add_fingers(rig, limbs(side), side == Side::left ? "CC_Base_L_" : "CC_Base_R_",
                  {"Thumb", "Index", "Mid", "Ring", "Pinky"});
  }

  // The Unreal Engine mannequin (UE4, and UE5's Manny and Quinn with five spine joints):
  // pelvis, spine_01, upperarm_l, lowerarm_l, thigh_l, calf_l, ball_l, index_01_l, ...
  void build_unreal() {
    const Rig rig = Rig::unreal;
    add_names(rig, {{{{"pelvis"}, {"spine_01"}, {"spine_02"}, {"spine_05", "spine_03"}, {"neck_01"}, {"head"}}},
                    {"l", "r"},
                    {{{"clavicle_{}"}, {"upperarm_{}"}, {"lowerarm_{}"}, {"hand_{}"}, {"thigh_{}"},
                      {"calf_{}"}, {"foot_{}"}, {"ball_{}"}}}});
    for (Side side : {Side::left, Side::right}) {
      const Limbs limb = limbs(side);
      const std::array<std::array<Bone, 3>, 5> fingers = {limb.thumb, limb.index, limb.middle,
                                                          limb.ring, limb.little};
      const std::array<const char*, 5> names = {"thumb", "index", "middle", "ring", "pinky"};
      for (std::size_t f = 0; f < fingers.size(); ++f)
        for (std::size_t k = 0; k < 3; ++k)
          add(rig, fingers[f][k], {std::string(names[f]) + "_0" + std::to_string(k + 1) +
                                   (side == Side::left ? "_l" : "_r")});
    }
  }

  // Rokoko Studio's skeleton: Hips, Spine1..Spine4, LeftThigh, LeftShin, LeftToe, and fingers
  // numbered from the thumb (LeftFinger1Metacarpal, LeftFinger2Proximal, LeftFinger2Medial, ...).
  void build_rokoko() {
    const Rig rig = Rig::rokoko;
    add_names(rig, {{{{"Hips"}, {"Spine1", "Spine"}, {"Spine2"}, {"Spine4", "Spine3"}, {"Neck"}, {"Head"}}},
                    {"Left", "Right"},
                    {{{"{}Shoulder"}, {"{}Arm"}, {"{}ForeArm"}, {"{}Hand"}, {"{}Thigh", "{}UpLeg"},
                      {"{}Shin", "{}Leg"}, {"{}Foot"}, {"{}Toe", "{}ToeBase"}}}});
    for (Side side : {Side::left, Side::right}) {
      const std::string s = side == Side::left ? "Left" : "Right";
      const Limbs limb = limbs(side);
      add(rig, limb.thumb[0], {s + "Finger1Metacarpal"});
      add(rig, limb.thumb[1], {s + "Finger1Proximal"});
      add(rig, limb.thumb[2], {s + "Finger1Distal"});
      const std::array<std::array<Bone, 3>, 4> fingers = {limb.index, limb.middle, limb.ring,
                                                          limb.little};
      for (std::size_t f = 0; f < fingers.size(); ++f) {
        const std::string finger = s + "Finger" + std::to_string(f + 2);
        add(rig, fingers[f][0], {finger + "Proximal"});
        add(rig, fingers[f][1], {finger + "Medial"});
        add(rig, fingers[f][2], {finger + "Distal"});
      }
    }
  }

  // VRM: the humanoid bone names themselves, then VRoid Studio's node names.
  void build_vrm() {
    const Rig rig = Rig::vrm;
    const std::array<const char*, 6> trunk = {"Hips", "Spine", "Chest", "UpperChest", "Neck",
                                              "Head"};
    for (std::size_t i = 0; i < trunk.size(); ++i) {
      const Bone bone = bone_at(static_cast<int>(i));
      add(rig, bone, {std::string(kBoneNames[i]), std::string("J_Bip_C_") + trunk[i]});
    }
    for (Side side : {Side::left, Side::right}) {
      const std::string v = side == Side::left ? "J_Bip_L_" : "J_Bip_R_";
      const Limbs limb = limbs(side);
      const std::array<std::pair<Bone, const char*>, 8> parts = {
          std::pair{limb.shoulder, "Shoulder"}, {limb.upper_arm, "UpperArm"},
          {limb.lower_arm, "LowerArm"},        {limb.hand, "Hand"},
          {limb.upper_leg, "UpperLeg"},        {limb.lower_leg, "LowerLeg"},
          {limb.foot, "Foot"},                 {limb.toes, "ToeBase"}};
      for (const auto& [bone, vroid] : parts)
        add(rig, bone, {std::string(bone_name(bone)), v + vroid});
      const std::array<std::array<Bone, 3>, 5> fingers = {limb.thumb, limb.index, limb.middle,
                                                          limb.ring, limb.little};
      for (const auto& finger : fingers) {
        for (Bone bone : finger) add(rig, bone, {std::string(bone_name(bone))});
      }
      add_fingers(rig, limb, v, {"Thumb", "Index", "Middle", "Ring", "Little"});
    }
  }

  std::deque<std::string> storage_;  // stable addresses for the views below
  std::array<std::array<std::vector<std::string_view>, kBoneCount>, kRigs.size()> tables_;
  std::array<std::array<std::vector<std::string>, kBoneCount>, kRigs.size()> normalized_;
};

const NameTables& tables() {
  static const NameTables instance;
  return instance;
}

}  // namespace

std::span<const Bone> all_bones() {
  static const auto bones = [] {
    std::array<Bone, kBoneCount> out{};
    for (int i = 0; i < kBoneCount; ++i) out[static_cast<std::size_t>(i)] = bone_at(i);
    return out;
  }();
  return bones;
}

std::string_view bone_name(Bone bone) { return kBoneNames[static_cast<std::size_t>(index(bone))]; }

std::optional<Bone> parse_bone_name(std::string_view name) {
  const std::string wanted = normalize(name);
  for (int i = 0; i < kBoneCount; ++i) {
    if (normalize(kBoneNames[static_cast<std::size_t>(i)]) == wanted) return bone_at(i);
  }
  return std::nullopt;
}

std::optional<Bone> canonical_parent(Bone bone) {
  switch (bone) {
    case hips: return std::nullopt;
    case spine: return hips;
    case chest: return spine;
    case upper_chest: return chest;
    case neck: return upper_chest;
    case head: return neck;
    case left_shoulder:
    case right_shoulder: return upper_chest;
    case left_upper_leg:
    case right_upper_leg: return hips;
    default: break;
  }
  for (Side side : {Side::left, Side::right}) {
    const Limbs limb = limbs(side);
    if (bone == limb.upper_arm) return limb.shoulder;
    if (bone == limb.lower_arm) return limb.upper_arm;
    if (bone == limb.hand) return limb.lower_arm;
    if (bone == limb.lower_leg) return limb.upper_leg;
    if (bone == limb.foot) return limb.lower_leg;
    if (bone == limb.toes) return limb.foot;
    for (const auto& finger : {limb.thumb, limb.index, limb.middle, limb.ring, limb.little}) {
      if (bone == finger[0]) return limb.hand;
      if (bone == finger[1]) return finger[0];
      if (bone == finger[2]) return finger[1];
    }
  }
  return std::nullopt;
}

Bone mirrored(Bone bone) {
  const int i = index(bone);
  const auto left_of = [](Bone first_left, Bone first_right, int count, int at) -> std::optional<int> {
    const int offset = at - index(first_left);
    if (offset >= 0 && offset < count) return index(first_right) + offset;
    const int back = at - index(first_right);
    if (back >= 0 && back < count) return index(first_left) + back;
    return std::nullopt;
  };
  if (auto arm = left_of(left_shoulder, right_shoulder, 4, i)) return bone_at(*arm);
  if (auto leg = left_of(left_upper_leg, right_upper_leg, 4, i)) return bone_at(*leg);
  if (auto finger = left_of(left_thumb_metacarpal, right_thumb_metacarpal, 15, i))
    return bone_at(*finger);
  return bone;
}

bool is_finger(Bone bone) { return index(bone) >= index(left_thumb_metacarpal); }

std::span<const Bone> required_bones() { return kRequiredAll; }

std::span<const Bone> salient_bones() { return kSalient; }

std::string_view rig_name(Rig rig) {
  switch (rig) {
    case Rig::mixamo: return "mixamo";
    case Rig::zeggs: return "zeggs";
    case Rig::bandai: return "bandai";
    case Rig::cmu: return "cmu";
    case Rig::vrm: return "vrm";
    case Rig::character_creator: return "character-creator";
    case Rig::unreal: return "unreal";
    case Rig::humanik: return "humanik";
    case Rig::rokoko: return "rokoko";
  }
  return "unknown";
}

std::span<const Rig> all_rigs() { return kRigs; }

std::span<const std::string_view> rig_joint_names(Rig rig, Bone bone) {
  return tables().names(rig, bone);
}

std::optional<int> BoneMap::find(Bone bone) const {
  const int joint = joints_[static_cast<std::size_t>(index(bone))];
  if (joint < 0) return std::nullopt;
  return joint;
}

int BoneMap::require(Bone bone) const {
  auto joint = find(bone);
  if (!joint) fail("bone map: bone '{}' is not mapped to a joint", bone_name(bone));
  return *joint;
}

void BoneMap::set(Bone bone, int joint) {
  joints_[static_cast<std::size_t>(index(bone))] = joint < 0 ? -1 : joint;
}

std::optional<Bone> BoneMap::bone_of(int joint) const {
  for (int i = 0; i < kBoneCount; ++i) {
    if (joints_[static_cast<std::size_t>(i)] == joint && joint >= 0) return bone_at(i);
  }
  return std::nullopt;
}

int BoneMap::mapped_count() const {
  int count = 0;
  for (int joint : joints_) count += joint >= 0 ? 1 : 0;
  return count;
}

BoneMap map_bones(const Skeleton& skeleton, Rig rig) {
  std::unordered_map<std::string, int> by_normalized_name;
  for (int j = 0; j < skeleton.size(); ++j)
    by_normalized_name.emplace(normalize(skeleton.joint(j).name), j);
  BoneMap map;
  map.rig = rig;
  for (Bone bone : all_bones()) {
    for (const std::string& name : tables().normalized(rig, bone)) {
      auto it = by_normalized_name.find(name);
      if (it != by_normalized_name.end()) {
        map.set(bone, it->second);
        break;
      }
    }
  }
  return map;
}

std::vector<Bone> missing_required_bones(const BoneMap& map) {
  std::vector<Bone> missing;
  for (Bone bone : required_bones()) {
    if (!map.has(bone)) missing.push_back(bone);
  }
  return missing;
}

namespace {

std::optional<int> joint_named(const Skeleton& skeleton, const std::string& name) {
  for (int j = 0; j < skeleton.size(); ++j)
    if (skeleton.joint(j).name == name) return j;
  const std::string wanted = normalize(name);
  for (int j = 0; j < skeleton.size(); ++j)
    if (normalize(skeleton.joint(j).name) == wanted) return j;
  return std::nullopt;
}

std::string missing_list(const BoneMap& map) {
  std::string missing;
  for (Bone bone : missing_required_bones(map)) {
    if (!missing.empty()) missing += ", ";
    missing += bone_name(bone);
  }
  return missing;
}

}  // namespace

std::vector<BoneAssignment> read_bone_map(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail("{}: cannot read the bone map (no such file, or not readable)", file.string());
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    fail("{}: not a JSON bone map (expected an object like {{\"hips\": \"pelvis\"}})", file.string());
  }
  if (!json.is_object())
    fail("{}: a bone map is a JSON object from humanoid bone names to joint names", file.string());
  std::vector<BoneAssignment> out;
  for (const auto& [key, value] : json.items()) {
    const auto bone = parse_bone_name(key);
    if (!bone)
      fail("{}: '{}' is not a humanoid bone name (VRM names: hips, spine, chest, upperChest, neck, "
           "head, leftShoulder, leftUpperArm, leftLowerArm, leftHand, leftUpperLeg, ...)",
           file.string(), key);
    if (!value.is_string() || value.get<std::string>().empty())
      fail("{}: \"{}\" must name a joint (a non-empty string)", file.string(), key);
    for (const auto& earlier : out)
      if (earlier.bone == *bone)
        fail("{}: bone '{}' is mapped twice", file.string(), bone_name(*bone));
    out.push_back({*bone, value.get<std::string>()});
  }
  if (out.empty()) fail("{}: the bone map is empty", file.string());
  return out;
}

bool bone_map_fits(const Skeleton& skeleton, std::span<const BoneAssignment> assignments) {
  return std::all_of(assignments.begin(), assignments.end(), [&](const BoneAssignment& a) {
    return joint_named(skeleton, a.joint).has_value();
  });
}

BoneMap map_bones(const Skeleton& skeleton, std::span<const BoneAssignment> assignments,
                  std::string_view source, std::string_view map_source) {
  BoneMap map;
  for (Rig rig : all_rigs()) {
    BoneMap candidate = map_bones(skeleton, rig);
    if (candidate.mapped_count() > map.mapped_count()) map = candidate;
  }
  for (const BoneAssignment& a : assignments) {
    const auto joint = joint_named(skeleton, a.joint);
    if (!joint)
      fail("{}: {} maps '{}' to joint '{}', which the skeleton does not have", source, map_source,
           bone_name(a.bone), a.joint);
    // A joint plays one bone: the map's choice takes it from the table's.
    if (auto previous = map.bone_of(*joint)) map.set(*previous, -1);
    map.set(a.bone, *joint);
  }
  if (!assignments.empty()) map.rig.reset();
  if (!missing_required_bones(map).empty())
    fail("{}: with {}, the humanoid bones {} are still unmapped", source, map_source,
         missing_list(map));
  return map;
}

BoneMap map_bones(const Skeleton& skeleton, std::string_view source) {
  std::optional<BoneMap> best;
  for (Rig rig : all_rigs()) {
    BoneMap candidate = map_bones(skeleton, rig);
    if (!missing_required_bones(candidate).empty()) continue;
    if (!best || candidate.mapped_count() > best->mapped_count()) best = candidate;
  }
  if (best) return *best;
  // Report against the table that came closest.
  BoneMap closest;
  for (Rig rig : all_rigs()) {
    BoneMap candidate = map_bones(skeleton, rig);
    if (candidate.mapped_count() > closest.mapped_count()) closest = candidate;
  }
  fail("{}: not a humanoid skeleton the bone map knows (closest rig table: {}; missing {}; name "
       "them with --bone-map)",
       source, closest.rig ? rig_name(*closest.rig) : "none", missing_list(closest));
}

}  // namespace orate::motion
