#include "orate/face/arkit.hpp"

#include <algorithm>
#include <cctype>

#include "orate/core/strings.hpp"
#include "orate/core/error.hpp"

namespace orate::face {

namespace {

using enum BlendShape;

struct ShapeInfo {
  BlendShape shape;
  std::string_view name;
  ShapeGroup group;
};

constexpr auto kEyes = ShapeGroup::eyes;
constexpr auto kJaw = ShapeGroup::jaw;
constexpr auto kMouth = ShapeGroup::mouth;
constexpr auto kBrows = ShapeGroup::brows;
constexpr auto kCheeks = ShapeGroup::cheeks;
constexpr auto kNose = ShapeGroup::nose;
constexpr auto kTongue = ShapeGroup::tongue;

constexpr std::array<ShapeInfo, kBlendShapeCount> kShapes = {{
    {eyeBlinkLeft, "eyeBlinkLeft", kEyes},
    {eyeLookDownLeft, "eyeLookDownLeft", kEyes},
    {eyeLookInLeft, "eyeLookInLeft", kEyes},
    {eyeLookOutLeft, "eyeLookOutLeft", kEyes},
    {eyeLookUpLeft, "eyeLookUpLeft", kEyes},
    {eyeSquintLeft, "eyeSquintLeft", kEyes},
    {eyeWideLeft, "eyeWideLeft", kEyes},
    {eyeBlinkRight, "eyeBlinkRight", kEyes},
    {eyeLookDownRight, "eyeLookDownRight", kEyes},
    {eyeLookInRight, "eyeLookInRight", kEyes},
    {eyeLookOutRight, "eyeLookOutRight", kEyes},
    {eyeLookUpRight, "eyeLookUpRight", kEyes},
    {eyeSquintRight, "eyeSquintRight", kEyes},
    {eyeWideRight, "eyeWideRight", kEyes},
    {jawForward, "jawForward", kJaw},
    {jawRight, "jawRight", kJaw},
    {jawLeft, "jawLeft", kJaw},
    {jawOpen, "jawOpen", kJaw},
    {mouthClose, "mouthClose", kMouth},
    {mouthFunnel, "mouthFunnel", kMouth},
    {mouthPucker, "mouthPucker", kMouth},
    {mouthRight, "mouthRight", kMouth},
    {mouthLeft, "mouthLeft", kMouth},
    {mouthSmileLeft, "mouthSmileLeft", kMouth},
    {mouthSmileRight, "mouthSmileRight", kMouth},
    {mouthFrownLeft, "mouthFrownLeft", kMouth},
    {mouthFrownRight, "mouthFrownRight", kMouth},
    {mouthDimpleLeft, "mouthDimpleLeft", kMouth},
    {mouthDimpleRight, "mouthDimpleRight", kMouth},
    {mouthStretchLeft, "mouthStretchLeft", kMouth},
    {mouthStretchRight, "mouthStretchRight", kMouth},
    {mouthRollLower, "mouthRollLower", kMouth},
    {mouthRollUpper, "mouthRollUpper", kMouth},
    {mouthShrugLower, "mouthShrugLower", kMouth},
    {mouthShrugUpper, "mouthShrugUpper", kMouth},
    {mouthPressLeft, "mouthPressLeft", kMouth},
    {mouthPressRight, "mouthPressRight", kMouth},
    {mouthLowerDownLeft, "mouthLowerDownLeft", kMouth},
    {mouthLowerDownRight, "mouthLowerDownRight", kMouth},
    {mouthUpperUpLeft, "mouthUpperUpLeft", kMouth},
    {mouthUpperUpRight, "mouthUpperUpRight", kMouth},
    {browDownLeft, "browDownLeft", kBrows},
    {browDownRight, "browDownRight", kBrows},
    {browInnerUp, "browInnerUp", kBrows},
    {browOuterUpLeft, "browOuterUpLeft", kBrows},
    {browOuterUpRight, "browOuterUpRight", kBrows},
    {cheekPuff, "cheekPuff", kCheeks},
    {cheekSquintLeft, "cheekSquintLeft", kCheeks},
    {cheekSquintRight, "cheekSquintRight", kCheeks},
    {noseSneerLeft, "noseSneerLeft", kNose},
    {noseSneerRight, "noseSneerRight", kNose},
    {tongueOut, "tongueOut", kTongue},
}};

// The table above is indexed by the enum: a misordered entry would silently rename channels.
constexpr bool table_matches_enum() {
  for (int i = 0; i < kBlendShapeCount; ++i)
    if (static_cast<int>(kShapes[static_cast<std::size_t>(i)].shape) != i) return false;
  return true;
}
static_assert(table_matches_enum(), "kShapes must list the blend shapes in enum order");
static_assert(static_cast<int>(tongueOut) + 1 == kBlendShapeCount);

constexpr std::array<BlendShape, kBlendShapeCount> all_shapes() {
  std::array<BlendShape, kBlendShapeCount> out{};
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = kShapes[i].shape;
  return out;
}
constexpr auto kAllShapes = all_shapes();

// Groups are contiguous runs of the canonical order (eyes first, then jaw, mouth, ...): each group
// is a subspan of kAllShapes.
struct GroupRange {
  ShapeGroup group;
  BlendShape first;
  BlendShape last;
  std::string_view name;
};
constexpr std::array<GroupRange, kShapeGroupCount> kGroups = {{
    {ShapeGroup::jaw, jawForward, jawOpen, "jaw"},
    {ShapeGroup::mouth, mouthClose, mouthUpperUpRight, "mouth"},
    {ShapeGroup::brows, browDownLeft, browOuterUpRight, "brows"},
    {ShapeGroup::eyes, eyeBlinkLeft, eyeWideRight, "eyes"},
    {ShapeGroup::cheeks, cheekPuff, cheekSquintRight, "cheeks"},
    {ShapeGroup::nose, noseSneerLeft, noseSneerRight, "nose"},
    {ShapeGroup::tongue, tongueOut, tongueOut, "tongue"},
}};

constexpr bool groups_are_contiguous() {
  for (std::size_t g = 0; g < kGroups.size(); ++g) {
    if (static_cast<std::size_t>(kGroups[g].group) != g) return false;
    for (int i = static_cast<int>(kGroups[g].first); i <= static_cast<int>(kGroups[g].last); ++i)
      if (kShapes[static_cast<std::size_t>(i)].group != kGroups[g].group) return false;
  }
  return true;
}
static_assert(groups_are_contiguous(), "each ShapeGroup must be a contiguous run in enum order");

constexpr std::array<std::string_view, kRotationCount> kRotationNames = {
    "headYaw",    "headPitch",    "headRoll",    "leftEyeYaw",   "leftEyePitch",
    "leftEyeRoll", "rightEyeYaw", "rightEyePitch", "rightEyeRoll",
};
constexpr std::array<Rotation, kRotationCount> kAllRotations = {
    Rotation::headYaw,     Rotation::headPitch,    Rotation::headRoll,
    Rotation::leftEyeYaw,  Rotation::leftEyePitch, Rotation::leftEyeRoll,
    Rotation::rightEyeYaw, Rotation::rightEyePitch, Rotation::rightEyeRoll,
};

std::string capitalized(std::string_view camel) {
  std::string out(camel);
  if (!out.empty()) out[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(out[0])));
  return out;
}

}  // namespace

BlendShape blend_shape_at(int i) {
  if (i < 0 || i >= kBlendShapeCount)
    fail("blend shape index {} is outside [0, {})", i, kBlendShapeCount);
  return static_cast<BlendShape>(i);
}

std::string_view name(BlendShape shape) { return kShapes[static_cast<std::size_t>(shape)].name; }

std::string livelink_name(BlendShape shape) { return capitalized(name(shape)); }

ShapeGroup group_of(BlendShape shape) { return kShapes[static_cast<std::size_t>(shape)].group; }

std::string_view to_string(ShapeGroup group) {
  return kGroups[static_cast<std::size_t>(group)].name;
}

std::span<const BlendShape> all_blend_shapes() { return kAllShapes; }

std::span<const BlendShape> blend_shapes_in(ShapeGroup group) {
  const auto& range = kGroups[static_cast<std::size_t>(group)];
  auto first = static_cast<std::size_t>(range.first);
  auto count = static_cast<std::size_t>(range.last) - first + 1;
  return std::span<const BlendShape>(kAllShapes).subspan(first, count);
}

std::optional<BlendShape> find_blend_shape(std::string_view text) {
  for (const auto& info : kShapes)
    if (iequals_ascii(info.name, text)) return info.shape;
  return std::nullopt;
}

bool is_lip_sync_channel(BlendShape shape) {
  auto group = group_of(shape);
  return group == ShapeGroup::jaw || group == ShapeGroup::mouth || group == ShapeGroup::tongue;
}

std::string livelink_name(Rotation rotation) {
  return capitalized(kRotationNames[static_cast<std::size_t>(rotation)]);
}

std::span<const Rotation> all_rotations() { return kAllRotations; }

std::optional<Rotation> find_rotation(std::string_view text) {
  for (std::size_t i = 0; i < kRotationNames.size(); ++i)
    if (iequals_ascii(kRotationNames[i], text)) return kAllRotations[i];
  return std::nullopt;
}

}  // namespace orate::face
