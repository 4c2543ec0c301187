// The canonical humanoid bones (VRM 1.0's list) and name tables for common rigs, so code can ask
// for "the left hand" of any skeleton instead of indexing joints.
//
//   using namespace orate::motion;
//   Clip clip = read_bvh("take.bvh");
//   BoneMap bones = map_bones(clip.skeleton);             // detects Mixamo, ZEGGS, Bandai, ...
//   int hand = bones.require(Bone::left_hand);            // joint index; throws when unmapped
//   if (auto toes = bones.find(Bone::left_toes)) use(*toes);
//   for (Bone bone : salient_bones()) ...                 // head, hands, elbows, knees, feet
//
// Names are matched without case, punctuation or a namespace prefix ("mixamorig:LeftArm",
// "LEFTARM" and "left_arm" are the same name). Rig tables (see docs/motion.md for the full list):
//   mixamo  Mixamo and Ready Player Me: Hips Spine Spine1 Spine2 Neck Head LeftShoulder LeftArm
//           LeftForeArm LeftHand LeftHandIndex1..3 LeftUpLeg LeftLeg LeftFoot LeftToeBase
//   zeggs   ZeroEGGS (Mixamo-like with Spine..Spine3, Neck, Neck1, fingers 1..4)
//   bandai  Bandai Namco Research: Hips Spine Chest Neck Head Shoulder_L UpperArm_L LowerArm_L
//           Hand_L UpperLeg_L LowerLeg_L Foot_L Toes_L
//   cmu     CMU mocap (BVH conversions and ASF names): LowerBack Spine Spine1 ... / lfemur ltibia
//   vrm     VRM humanoid bone names themselves, and VRoid's J_Bip_C_Hips, J_Bip_L_UpperArm, ...
//   character-creator  Character Creator / iClone / ActorCore: CC_Base_Hip CC_Base_Waist
//           CC_Base_Spine01 CC_Base_L_Clavicle CC_Base_L_Upperarm CC_Base_L_Thigh CC_Base_L_Calf
//   unreal  the Unreal mannequin: pelvis spine_01 clavicle_l upperarm_l lowerarm_l hand_l thigh_l
//           calf_l foot_l ball_l index_01_l
//   humanik MotionBuilder HumanIK: Mixamo's names, also as Character1_Hips, Character1_LeftArm
//   rokoko  Rokoko Studio: Hips Spine1..Spine4 LeftThigh LeftShin LeftToe LeftFinger2Proximal
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "orate/motion/skeleton.hpp"

namespace orate::motion {

enum class Bone : int {
  hips,
  spine,
  chest,
  upper_chest,
  neck,
  head,
  left_shoulder,
  left_upper_arm,
  left_lower_arm,
  left_hand,
  right_shoulder,
  right_upper_arm,
  right_lower_arm,
  right_hand,
  left_upper_leg,
  left_lower_leg,
  left_foot,
  left_toes,
  right_upper_leg,
  right_lower_leg,
  right_foot,
  right_toes,
  left_thumb_metacarpal,
  left_thumb_proximal,
  left_thumb_distal,
  left_index_proximal,
  left_index_intermediate,
  left_index_distal,
  left_middle_proximal,
  left_middle_intermediate,
  left_middle_distal,
  left_ring_proximal,
  left_ring_intermediate,
  left_ring_distal,
  left_little_proximal,
  left_little_intermediate,
  left_little_distal,
  right_thumb_metacarpal,
  right_thumb_proximal,
  right_thumb_distal,
  right_index_proximal,
  right_index_intermediate,
  right_index_distal,
  right_middle_proximal,
  right_middle_intermediate,
  right_middle_distal,
  right_ring_proximal,
  right_ring_intermediate,
  right_ring_distal,
  right_little_proximal,
  right_little_intermediate,
  right_little_distal,
};

inline constexpr int kBoneCount = static_cast<int>(Bone::right_little_distal) + 1;

// Every bone, in enum order (parents before children).
std::span<const Bone> all_bones();
// VRM 1.0 name: "hips", "leftUpperArm", "rightLittleDistal", ...
std::string_view bone_name(Bone bone);
std::optional<Bone> parse_bone_name(std::string_view name);  // VRM names, case-insensitive
// The nearest canonical ancestor (hips has none): chest -> spine, left_hand -> left_lower_arm.
std::optional<Bone> canonical_parent(Bone bone);
// The same bone on the other side (left_hand <-> right_hand); the trunk maps to itself.
Bone mirrored(Bone bone);
bool is_finger(Bone bone);

// The bones every humanoid mapping must have (hips, spine, head, arms, hands, legs, feet).
std::span<const Bone> required_bones();
// Joints whose speed makes up motion strength: head, hands, lower arms (elbows), lower legs
// (knees), feet.
std::span<const Bone> salient_bones();

enum class Rig { mixamo, zeggs, bandai, cmu, vrm, character_creator, unreal, humanik, rokoko };
std::string_view rig_name(Rig rig);  // "mixamo", ...
std::span<const Rig> all_rigs();
// Joint names a rig uses for `bone`, most common first (empty when the rig lacks the bone).
std::span<const std::string_view> rig_joint_names(Rig rig, Bone bone);

// Which joint plays each canonical bone.
class BoneMap {
 public:
  BoneMap() { joints_.fill(-1); }

  std::optional<int> find(Bone bone) const;
  // Throws orate::Error naming the bone when it is unmapped.
  int require(Bone bone) const;
  bool has(Bone bone) const { return find(bone).has_value(); }
  void set(Bone bone, int joint);  // joint -1 unmaps
  // The bone a joint plays, when it plays one.
  std::optional<Bone> bone_of(int joint) const;
  int mapped_count() const;

  std::optional<Rig> rig;  // the rig table the mapping came from, when one did

 private:
  std::array<int, kBoneCount> joints_{};
};

// Maps a skeleton's joints with one rig's name table. Bones whose names are absent stay unmapped.
BoneMap map_bones(const Skeleton& skeleton, Rig rig);

// Tries every rig table and keeps the one that maps the most bones (ties go to the rig listed
// first by all_rigs(): zeggs, mixamo, bandai, cmu, vrm, character-creator, unreal, humanik,
// rokoko). Throws orate::Error listing the missing
// required bones when no table maps all of them; `source` names the skeleton in that message.
BoneMap map_bones(const Skeleton& skeleton, std::string_view source = "skeleton");

// A user's bone map (`--bone-map map.json`): humanoid bones and the joints that play them, for
// rigs no table knows or joints a table gets wrong.
struct BoneAssignment {
  Bone bone = Bone::hips;
  std::string joint;  // the joint's name as the skeleton has it (matched exactly, else as the
                      // tables match names: without case, punctuation or namespace)
};

// Reads a bone map file: a JSON object from VRM humanoid bone names (any case: "hips",
// "leftUpperArm", ...) to joint names, e.g. {"hips": "pelvis", "leftUpperArm": "upperarm_l"}.
// Throws orate::Error naming the file and the entry for a missing or malformed file, an unknown
// bone name, a value that is not a non-empty string, or two entries for one bone.
std::vector<BoneAssignment> read_bone_map(const std::filesystem::path& file);

// Whether every joint `assignments` names is in `skeleton` (a map written for one rig fits the
// takes on that rig only).
bool bone_map_fits(const Skeleton& skeleton, std::span<const BoneAssignment> assignments);

// The rig tables' mapping (the best one, complete or not), then `assignments` over it. Throws
// orate::Error naming `source` when a joint named by the map is not in the skeleton (`map_source`
// names the map) or when required bones are still unmapped.
BoneMap map_bones(const Skeleton& skeleton, std::span<const BoneAssignment> assignments,
                  std::string_view source, std::string_view map_source = "the bone map");

// The required bones `map` lacks.
std::vector<Bone> missing_required_bones(const BoneMap& map);

}  // namespace orate::motion
