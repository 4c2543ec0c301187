#include "orate/avatar/info.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "orate/avatar/face_mapping.hpp"
#include "orate/face/arkit.hpp"

namespace orate::avatar {
namespace {

std::string joined(const std::vector<std::string>& items, std::string_view none = "none") {
  if (items.empty()) return std::string(none);
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : " ") + item;
  return out;
}

std::string_view alpha_name(AlphaMode mode) {
  switch (mode) {
    case AlphaMode::mask: return "mask";
    case AlphaMode::blend: return "blend";
    case AlphaMode::opaque: break;
  }
  return "opaque";
}

}  // namespace

AvatarReport describe(const Avatar& avatar) {
  AvatarReport report;
  for (auto bone : motion::all_bones()) {
    auto name = std::string(motion::bone_name(bone));
    (avatar.humanoid.find(bone) ? report.present_humanoid : report.missing_humanoid).push_back(name);
  }
  for (auto bone : avatar.humanoid.missing_required())
    report.missing_required_humanoid.emplace_back(motion::bone_name(bone));
  auto names = avatar.morph_target_names();
  auto has = [&names](std::string_view name) {
    return std::find(names.begin(), names.end(), name) != names.end();
  };
  for (auto shape : face::all_blend_shapes()) {
    auto name = std::string(face::name(shape));
    (has(name) ? report.present_arkit : report.missing_arkit).push_back(name);
  }
  for (auto viseme : oculus_viseme_names()) {
    auto name = std::string(viseme);
    (has(name) ? report.present_visemes : report.missing_visemes).push_back(name);
  }
  for (const auto& name : names)
    if (!face::find_blend_shape(name) &&
        std::find(oculus_viseme_names().begin(), oculus_viseme_names().end(), name) ==
            oculus_viseme_names().end())
      report.other_targets.push_back(name);
  report.bounds = avatar.rest_bounds();
  return report;
}

std::string format_report(const Avatar& avatar, const AvatarReport& report) {
  std::string out;
  auto line = [&out](std::string text) { out += text + "\n"; };
  line(fmt::format("file: {}", avatar.source));
  if (!avatar.generator.empty()) line(fmt::format("generator: {}", avatar.generator));
  line(fmt::format("meshes: {} ({} vertices, {} triangles)", avatar.meshes.size(),
                   avatar.vertex_count(), avatar.triangle_count()));
  for (const auto& mesh : avatar.meshes) {
    std::size_t vertices = 0, triangles = 0;
    for (const auto& p : mesh.primitives) {
      vertices += p.vertex_count();
      triangles += p.triangle_count();
    }
    line(fmt::format("  {}: {} vertices, {} triangles, {} primitive(s), {} morph targets{}",
                     mesh.name, vertices, triangles, mesh.primitives.size(),
                     mesh.target_names.size(), mesh.skin >= 0 ? ", skinned" : ", rigid"));
  }
  if (avatar.skins.empty()) {
    line("skins: none (not animatable)");
  } else {
    line(fmt::format("skins: {}", avatar.skins.size()));
    for (const auto& skin : avatar.skins)
      line(fmt::format("  {}: {} joints", skin.name.empty() ? "(unnamed)" : skin.name,
                       skin.joints.size()));
  }
  const auto& humanoid = avatar.humanoid;
  line(fmt::format("humanoid: {}{}, {} of {} bones", to_string(humanoid.source),
                   humanoid.rig ? fmt::format(" ({})", motion::rig_name(*humanoid.rig)) : "",
                   report.present_humanoid.size(), motion::kBoneCount));
  line(fmt::format("  missing required: {}", joined(report.missing_required_humanoid)));
  line(fmt::format("  missing: {}", joined(report.missing_humanoid)));
  auto node_name = [&avatar](int node) {
    return node >= 0 ? avatar.nodes[static_cast<std::size_t>(node)].name : std::string("none");
  };
  line(fmt::format("  eyes: {} / {}, jaw: {}", node_name(humanoid.left_eye),
                   node_name(humanoid.right_eye), node_name(humanoid.jaw)));
  auto names = avatar.morph_target_names();
  line(fmt::format("morph targets: {} distinct names", names.size()));
  line(fmt::format("  ARKit-52: {} of {} present; missing: {}", report.present_arkit.size(),
                   face::kBlendShapeCount, joined(report.missing_arkit)));
  line(fmt::format("  visemes (Oculus): {} of {} present: {}", report.present_visemes.size(),
                   oculus_viseme_names().size(), joined(report.present_visemes)));
  if (!report.missing_visemes.empty())
    line(fmt::format("  visemes missing: {}", joined(report.missing_visemes)));
  line(fmt::format("  other targets: {}", joined(report.other_targets)));
  if (!avatar.expressions.empty()) {
    std::vector<std::string> list;
    for (const auto& e : avatar.expressions)
      list.push_back(fmt::format("{}({})", e.name, e.binds.size()));
    line(fmt::format("expressions: {}", joined(list)));
  }
  auto mapping = face_mapping(avatar);
  std::size_t direct = 0, fallback = 0;
  for (const auto& drive : mapping.targets) (drive.kind == DriveKind::arkit ? direct : fallback)++;
  line(fmt::format("face mapping: {} targets driven by their ARKit channel, {} through visemes or "
                   "VRM expressions, {} undriven",
                   direct, fallback, mapping.unmapped.size()));
  line(fmt::format("materials: {}", avatar.materials.size()));
  for (const auto& m : avatar.materials) {
    std::string texture = "none";
    if (m.base_color_texture >= 0) {
      const auto& t = avatar.textures[static_cast<std::size_t>(m.base_color_texture)];
      texture = fmt::format("{} {}x{} {}", t.name.empty() ? "(unnamed)" : t.name, t.width, t.height,
                            t.mime_type);
    }
    line(fmt::format("  {}: base colour ({:.2f} {:.2f} {:.2f} {:.2f}), texture {}, {}{}", m.name,
                     m.base_color_factor[0], m.base_color_factor[1], m.base_color_factor[2],
                     m.base_color_factor[3], texture, alpha_name(m.alpha_mode),
                     m.double_sided ? ", double-sided" : ""));
  }
  std::size_t texture_bytes = 0;
  for (const auto& t : avatar.textures) texture_bytes += t.rgba.size();
  line(fmt::format("textures: {} ({:.1f} MB decoded RGBA8)", avatar.textures.size(),
                   static_cast<double>(texture_bytes) / 1e6));
  line(fmt::format("extensions used: {}", joined(avatar.extensions_used)));
  line(fmt::format("extensions required: {}", joined(avatar.extensions_required)));
  const auto& b = report.bounds;
  line(fmt::format("bounds (m): min ({:.3f} {:.3f} {:.3f}) max ({:.3f} {:.3f} {:.3f}) size "
                   "({:.3f} {:.3f} {:.3f})",
                   b.min.x(), b.min.y(), b.min.z(), b.max.x(), b.max.y(), b.max.z(), b.size().x(),
                   b.size().y(), b.size().z()));
  return out;
}

}  // namespace orate::avatar
