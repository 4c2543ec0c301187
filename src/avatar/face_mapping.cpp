#include "orate/avatar/face_mapping.hpp"

#include "orate/core/strings.hpp"

#include <algorithm>
#include <cctype>
#include <map>

namespace orate::avatar {
namespace {

using face::BlendShape;
using B = BlendShape;

struct TableRow {
  std::string_view name;
  std::vector<ArkitTerm> terms;
};

// Hand-authored approximations of each shape from ARKit channels (docs/avatar.md explains the
// choices). Negative terms keep a shape off while another lip shape is active: an open mouth that
// is also funnelled is "oh", not "aa".
const std::vector<TableRow>& viseme_table() {
  static const std::vector<TableRow> kTable = {
      {"viseme_sil", {}},
      {"viseme_PP", {{B::mouthClose, 1.0f}, {B::mouthPressLeft, 0.25f}, {B::mouthPressRight, 0.25f},
                     {B::mouthRollLower, 0.25f}, {B::mouthRollUpper, 0.25f}}},
      {"viseme_FF", {{B::mouthRollLower, 0.7f}, {B::mouthUpperUpLeft, 0.25f},
                     {B::mouthUpperUpRight, 0.25f}}},
      {"viseme_TH", {{B::tongueOut, 1.0f}}},
      {"viseme_DD", {{B::jawOpen, 0.4f}, {B::mouthLowerDownLeft, 0.3f},
                     {B::mouthLowerDownRight, 0.3f}, {B::mouthClose, -0.5f}}},
      {"viseme_kk", {{B::jawOpen, 0.35f}, {B::mouthShrugLower, 0.3f}, {B::mouthShrugUpper, 0.3f}}},
      {"viseme_CH", {{B::mouthFunnel, 0.4f}, {B::mouthPucker, 0.3f}, {B::mouthUpperUpLeft, 0.2f},
                     {B::mouthUpperUpRight, 0.2f}}},
      {"viseme_SS", {{B::mouthStretchLeft, 0.4f}, {B::mouthStretchRight, 0.4f},
                     {B::mouthSmileLeft, 0.15f}, {B::mouthSmileRight, 0.15f}, {B::jawOpen, -0.3f}}},
      {"viseme_nn", {{B::jawOpen, 0.25f}, {B::mouthShrugUpper, 0.4f}}},
      {"viseme_RR", {{B::mouthPucker, 0.5f}, {B::mouthFunnel, 0.3f}, {B::jawOpen, 0.2f}}},
      {"viseme_aa", {{B::jawOpen, 1.0f}, {B::mouthFunnel, -0.6f}, {B::mouthPucker, -0.6f},
                     {B::mouthStretchLeft, -0.3f}, {B::mouthStretchRight, -0.3f},
                     {B::mouthSmileLeft, -0.3f}, {B::mouthSmileRight, -0.3f}}},
      {"viseme_E", {{B::mouthStretchLeft, 0.5f}, {B::mouthStretchRight, 0.5f}, {B::jawOpen, 0.3f},
                    {B::mouthFunnel, -0.5f}, {B::mouthPucker, -0.5f}}},
      {"viseme_I", {{B::mouthSmileLeft, 0.5f}, {B::mouthSmileRight, 0.5f}, {B::jawOpen, 0.15f},
                    {B::mouthPucker, -0.5f}}},
      {"viseme_O", {{B::mouthFunnel, 0.9f}, {B::jawOpen, 0.2f}}},
      {"viseme_U", {{B::mouthPucker, 1.0f}}},
  };
  return kTable;
}

const std::vector<TableRow>& vrm_table() {
  static const std::vector<TableRow> kTable = {
      {"aa", {{B::jawOpen, 1.0f}, {B::mouthFunnel, -0.5f}, {B::mouthPucker, -0.5f}}},
      {"ih", {{B::mouthSmileLeft, 0.5f}, {B::mouthSmileRight, 0.5f}, {B::jawOpen, 0.1f}}},
      {"ou", {{B::mouthPucker, 1.0f}}},
      {"ee", {{B::mouthStretchLeft, 0.5f}, {B::mouthStretchRight, 0.5f}, {B::jawOpen, 0.3f}}},
      {"oh", {{B::mouthFunnel, 1.0f}, {B::jawOpen, 0.2f}}},
      {"blink", {{B::eyeBlinkLeft, 0.5f}, {B::eyeBlinkRight, 0.5f}}},
      {"blinkLeft", {{B::eyeBlinkLeft, 1.0f}}},
      {"blinkRight", {{B::eyeBlinkRight, 1.0f}}},
      {"happy", {{B::mouthSmileLeft, 0.4f}, {B::mouthSmileRight, 0.4f}, {B::cheekSquintLeft, 0.1f},
                 {B::cheekSquintRight, 0.1f}}},
      {"angry", {{B::browDownLeft, 0.35f}, {B::browDownRight, 0.35f}, {B::noseSneerLeft, 0.15f},
                 {B::noseSneerRight, 0.15f}}},
      {"sad", {{B::browInnerUp, 0.5f}, {B::mouthFrownLeft, 0.25f}, {B::mouthFrownRight, 0.25f}}},
      {"relaxed", {{B::mouthSmileLeft, 0.25f}, {B::mouthSmileRight, 0.25f},
                   {B::eyeSquintLeft, 0.25f}, {B::eyeSquintRight, 0.25f}}},
      {"surprised", {{B::browInnerUp, 0.4f}, {B::browOuterUpLeft, 0.15f},
                     {B::browOuterUpRight, 0.15f}, {B::eyeWideLeft, 0.15f},
                     {B::eyeWideRight, 0.15f}}},
      {"lookUp", {{B::eyeLookUpLeft, 0.5f}, {B::eyeLookUpRight, 0.5f}}},
      {"lookDown", {{B::eyeLookDownLeft, 0.5f}, {B::eyeLookDownRight, 0.5f}}},
      // The avatar's own left: its left eye turns outwards, its right eye inwards.
      {"lookLeft", {{B::eyeLookOutLeft, 0.5f}, {B::eyeLookInRight, 0.5f}}},
      {"lookRight", {{B::eyeLookInLeft, 0.5f}, {B::eyeLookOutRight, 0.5f}}},
  };
  return kTable;
}

const TableRow* find_row(const std::vector<TableRow>& table, std::string_view name) {
  for (const auto& row : table)
    if (iequals_ascii(row.name, name)) return &row;
  return nullptr;
}

// An ARKit channel a target plays directly: "jawOpen", "JawOpen", or a prefixed export name such
// as "blendShape1.jawOpen".
std::optional<BlendShape> direct_channel(std::string_view target) {
  if (auto shape = face::find_blend_shape(target)) return shape;
  if (auto dot = target.rfind('.'); dot != std::string_view::npos)
    return face::find_blend_shape(target.substr(dot + 1));
  return std::nullopt;
}

void add_terms(std::vector<ArkitTerm>& into, const std::vector<ArkitTerm>& terms, float scale) {
  for (const auto& term : terms) {
    auto it = std::find_if(into.begin(), into.end(),
                           [&](const ArkitTerm& t) { return t.channel == term.channel; });
    if (it == into.end())
      into.push_back({term.channel, term.weight * scale});
    else
      it->weight += term.weight * scale;
  }
}

}  // namespace

std::string_view to_string(DriveKind kind) {
  switch (kind) {
    case DriveKind::arkit: return "arkit";
    case DriveKind::viseme: return "viseme";
    case DriveKind::vrm_expression: return "vrm";
  }
  return "arkit";
}

float TargetDrive::evaluate(const std::array<float, face::kBlendShapeCount>& arkit) const {
  float sum = 0.0f;
  for (const auto& term : terms) sum += term.weight * arkit[static_cast<std::size_t>(face::index(term.channel))];
  return std::clamp(sum, 0.0f, 1.0f);
}

std::vector<ArkitTerm> viseme_from_arkit(std::string_view viseme_name) {
  const auto* row = find_row(viseme_table(), viseme_name);
  return row ? row->terms : std::vector<ArkitTerm>{};
}

std::vector<ArkitTerm> vrm_expression_from_arkit(std::string_view expression_name) {
  const auto* row = find_row(vrm_table(), expression_name);
  return row ? row->terms : std::vector<ArkitTerm>{};
}

std::span<const std::string_view> oculus_viseme_names() {
  static const auto kNames = [] {
    std::vector<std::string_view> names;
    for (const auto& row : viseme_table()) names.push_back(row.name);
    return names;
  }();
  return kNames;
}

std::span<const std::string_view> vrm_expression_names() {
  static const auto kNames = [] {
    std::vector<std::string_view> names;
    for (const auto& row : vrm_table()) names.push_back(row.name);
    return names;
  }();
  return kNames;
}

FaceMapping face_mapping(const Avatar& avatar) {
  FaceMapping mapping;
  auto names = avatar.morph_target_names();
  std::array<bool, face::kBlendShapeCount> direct{};
  for (const auto& name : names)
    if (auto channel = direct_channel(name)) direct[static_cast<std::size_t>(face::index(*channel))] = true;
  for (auto shape : face::all_blend_shapes())
    if (direct[static_cast<std::size_t>(face::index(shape))]) mapping.direct_channels.push_back(shape);

  // A fallback is used only when the avatar lacks every channel it reads, so no shape is driven
  // both directly and through a viseme or expression.
  auto usable = [&direct](const std::vector<ArkitTerm>& terms) {
    if (terms.empty()) return false;
    return std::none_of(terms.begin(), terms.end(), [&direct](const ArkitTerm& t) {
      return direct[static_cast<std::size_t>(face::index(t.channel))];
    });
  };

  std::map<std::string, TargetDrive> drives;
  for (const auto& name : names) {
    TargetDrive drive;
    drive.target = name;
    drive.refs = avatar.morph_targets_named(name);
    if (auto channel = direct_channel(name)) {
      drive.kind = DriveKind::arkit;
      drive.terms = {{*channel, 1.0f}};
    } else if (const auto* row = find_row(viseme_table(), name); row && usable(row->terms)) {
      drive.kind = DriveKind::viseme;
      drive.terms = row->terms;
    } else if (const auto* vrm = find_row(vrm_table(), name); vrm && usable(vrm->terms)) {
      drive.kind = DriveKind::vrm_expression;
      drive.terms = vrm->terms;
    } else {
      continue;
    }
    drives.emplace(name, std::move(drive));
  }
  // VRM expressions reach their morph targets through the bind weights.
  for (const auto& expression : avatar.expressions) {
    const auto* row = find_row(vrm_table(), expression.name);
    if (!row || !usable(row->terms)) continue;
    for (const auto& bind : expression.binds) {
      const auto& name = avatar.meshes[static_cast<std::size_t>(bind.target.mesh)]
                             .target_names[static_cast<std::size_t>(bind.target.target)];
      auto [it, fresh] = drives.try_emplace(name);
      auto& drive = it->second;
      if (fresh) {
        drive.target = name;
        drive.refs = avatar.morph_targets_named(name);
        drive.kind = DriveKind::vrm_expression;
      }
      if (drive.kind == DriveKind::arkit) continue;  // already an ARKit shape of its own
      drive.kind = DriveKind::vrm_expression;
      add_terms(drive.terms, row->terms, bind.weight);
    }
  }
  for (const auto& name : names) {
    auto it = drives.find(name);
    if (it == drives.end()) {
      mapping.unmapped.push_back(name);
    } else {
      mapping.targets.push_back(std::move(it->second));
    }
  }
  return mapping;
}

}  // namespace orate::avatar
