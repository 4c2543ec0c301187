// How ARKit-52 face weights drive an avatar's morph targets (see docs/avatar.md for the tables).
//
//   Avatar avatar = load_avatar("avatar.vrm");
//   FaceMapping mapping = face_mapping(avatar);
//   std::array<float, orate::face::kBlendShapeCount> arkit{};   // one FaceTrack frame
//   arkit[orate::face::index(orate::face::BlendShape::jawOpen)] = 0.6f;
//   for (const auto& drive : mapping.targets) {
//     float w = drive.evaluate(arkit);                 // clamp(sum of weight * channel, 0, 1)
//     for (auto ref : drive.refs) set_weight(ref.mesh, ref.target, w);
//   }
//
// Per morph-target name the mapping gives a linear combination of ARKit channels:
//  - a target named like an ARKit channel (any case) is driven by that channel alone;
//  - Oculus visemes (viseme_aa, PP, FF, TH, DD, kk, CH, SS, nn, RR, E, I, O, U, sil) and VRM
//    expressions (aa ih ou ee oh blink blinkLeft blinkRight happy angry sad relaxed surprised)
//    get a fixed combination approximating that shape from ARKit channels, but only when the avatar
//    has none of those channels as targets itself (so no shape is driven twice);
//  - VRM expressions reach their bound morph targets through the expression's bind weights.
// Targets with no mapping are listed in `unmapped` and keep their default weight.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "orate/avatar/avatar.hpp"
#include "orate/face/arkit.hpp"

namespace orate::avatar {

struct ArkitTerm {
  face::BlendShape channel;
  float weight;  // may be negative: e.g. viseme_aa = jawOpen - 0.5 mouthFunnel ...
};

enum class DriveKind { arkit, viseme, vrm_expression };
std::string_view to_string(DriveKind kind);  // "arkit", "viseme", "vrm"

struct TargetDrive {
  std::string target;                // the morph target name
  std::vector<MorphTargetRef> refs;  // every mesh target of that name
  DriveKind kind = DriveKind::arkit;
  std::vector<ArkitTerm> terms;      // merged: each channel at most once

  // clamp(sum of weight * arkit[channel], 0, 1).
  float evaluate(const std::array<float, face::kBlendShapeCount>& arkit) const;
};

struct FaceMapping {
  std::vector<TargetDrive> targets;  // one per driven morph target name, in avatar order
  std::vector<std::string> unmapped;  // morph target names nothing drives
  // ARKit channels the avatar has as targets of their own.
  std::vector<face::BlendShape> direct_channels;
};

FaceMapping face_mapping(const Avatar& avatar);

// The fixed tables behind face_mapping, for documentation and tests. Names as listed above
// ("viseme_aa" or "aa"); empty for a name outside the tables.
std::vector<ArkitTerm> viseme_from_arkit(std::string_view viseme_name);
std::vector<ArkitTerm> vrm_expression_from_arkit(std::string_view expression_name);
std::span<const std::string_view> oculus_viseme_names();   // the 15 viseme_* names
std::span<const std::string_view> vrm_expression_names();  // aa ih ou ee oh blink ... surprised

}  // namespace orate::avatar
