// The ARKit-52 face rig: Apple's blend shape names, their canonical order, and their groups.
//
//   using orate::face::BlendShape;
//   auto jaw = orate::face::find_blend_shape("JawOpen");       // case-insensitive: CSV headers
//   std::string_view name = orate::face::name(BlendShape::mouthClose);  // "mouthClose"
//   for (BlendShape s : orate::face::blend_shapes_in(orate::face::ShapeGroup::mouth)) ...
//
// The order is the one ARKit's face tracking reports and Live Link Face writes in its CSV:
// eyes (left, then right), jaw, mouth, brows, cheeks, nose, tongue. An enum value is the channel's
// index in a FaceTrack frame; name() is Apple's camelCase name (as glTF morph targets and VRM use
// it), livelink_name() the PascalCase spelling of the Live Link CSV header.
//
// Live Link also streams nine rotations (head yaw/pitch/roll and each eye's yaw/pitch/roll);
// Rotation names them in the CSV's order.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace orate::face {

enum class BlendShape : std::uint8_t {
  eyeBlinkLeft,
  eyeLookDownLeft,
  eyeLookInLeft,
  eyeLookOutLeft,
  eyeLookUpLeft,
  eyeSquintLeft,
  eyeWideLeft,
  eyeBlinkRight,
  eyeLookDownRight,
  eyeLookInRight,
  eyeLookOutRight,
  eyeLookUpRight,
  eyeSquintRight,
  eyeWideRight,
  jawForward,
  jawRight,
  jawLeft,
  jawOpen,
  mouthClose,
  mouthFunnel,
  mouthPucker,
  mouthRight,
  mouthLeft,
  mouthSmileLeft,
  mouthSmileRight,
  mouthFrownLeft,
  mouthFrownRight,
  mouthDimpleLeft,
  mouthDimpleRight,
  mouthStretchLeft,
  mouthStretchRight,
  mouthRollLower,
  mouthRollUpper,
  mouthShrugLower,
  mouthShrugUpper,
  mouthPressLeft,
  mouthPressRight,
  mouthLowerDownLeft,
  mouthLowerDownRight,
  mouthUpperUpLeft,
  mouthUpperUpRight,
  browDownLeft,
  browDownRight,
  browInnerUp,
  browOuterUpLeft,
  browOuterUpRight,
  cheekPuff,
  cheekSquintLeft,
  cheekSquintRight,
  noseSneerLeft,
  noseSneerRight,
  tongueOut,
};

inline constexpr int kBlendShapeCount = 52;

// The rig's regions. Jaw, mouth and tongue are what lip sync drives; brows, eyes, cheeks and nose
// belong to the upper face.
enum class ShapeGroup : std::uint8_t { jaw, mouth, brows, eyes, cheeks, nose, tongue };
inline constexpr int kShapeGroupCount = 7;

constexpr int index(BlendShape shape) { return static_cast<int>(shape); }
// Throws orate::Error for an index outside [0, 52).
BlendShape blend_shape_at(int index);

std::string_view name(BlendShape shape);           // "eyeBlinkLeft"
std::string livelink_name(BlendShape shape);        // "EyeBlinkLeft"
ShapeGroup group_of(BlendShape shape);
std::string_view to_string(ShapeGroup group);       // "jaw", "mouth", ...
std::span<const BlendShape> all_blend_shapes();     // the 52, in canonical order
std::span<const BlendShape> blend_shapes_in(ShapeGroup group);  // canonical order within it

// By name, ignoring ASCII case ("jawOpen", "JawOpen", "JAWOPEN"); nullopt when unknown.
std::optional<BlendShape> find_blend_shape(std::string_view name);

// True for the jaw, mouth and tongue groups: the channels a lip-sync model writes.
bool is_lip_sync_channel(BlendShape shape);

enum class Rotation : std::uint8_t {
  headYaw,
  headPitch,
  headRoll,
  leftEyeYaw,
  leftEyePitch,
  leftEyeRoll,
  rightEyeYaw,
  rightEyePitch,
  rightEyeRoll,
};
inline constexpr int kRotationCount = 9;

constexpr int index(Rotation rotation) { return static_cast<int>(rotation); }
std::string livelink_name(Rotation rotation);  // "HeadYaw", ..., "RightEyeRoll"
std::span<const Rotation> all_rotations();
std::optional<Rotation> find_rotation(std::string_view name);  // ignoring ASCII case

}  // namespace orate::face
