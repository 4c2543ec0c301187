// Semantic gestures read and drawn on an avatar; see gesture_sheet.hpp.
#include "orate/pipeline/gesture_sheet.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "orate/avatar/posing.hpp"
#include "orate/body/gesture_realiser.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/default_skeleton.hpp"
#include "orate/pipeline/avatar_animation.hpp"
#include "orate/pipeline/render_video.hpp"
#include "orate/render/contact_sheet.hpp"
#include "orate/render/gl_context.hpp"

namespace orate::pipeline {
namespace {

// The library's gestures as authored (no seeded variation, not mirrored) on the default
// skeleton, put on the avatar as a video would.
class Takes {
 public:
  explicit Takes(const avatar::Avatar& avatar)
      : avatar_(avatar), skeleton_(motion::default_skeleton()), bones_(motion::map_bones(skeleton_)),
        space_(skeleton_, bones_) {}
  struct Take {
    avatar::AvatarAnimation animation;
    double stroke = 0.0;  // seconds into it
  };
  Take operator()(const body::GestureLibrary& library, const body::Gesture& gesture, bool brisk) const {
    body::RealiseOptions realise;
    realise.vary = false;
    realise.brisk = brisk;
    const body::RealisedGesture take = body::realise(space_, library, gesture, realise);
    return {body_animation(take.clip, bones_, avatar_), take.stroke};
  }

 private:
  const avatar::Avatar& avatar_;
  motion::Skeleton skeleton_;
  motion::BoneMap bones_;
  body::GestureSpace space_;
};

// One gesture's take on the avatar, the camera of each of its frames and its stroke frame.
struct KeyFrame {
  avatar::AvatarAnimation animation;
  std::vector<render::Camera> cameras;
  int stroke_frame = 0;
  double stroke = 0.0;
};

KeyFrame key_frame(const avatar::Avatar& avatar, const Takes& takes, const body::GestureLibrary& library,
                   const body::Gesture& gesture, bool brisk, const render::RenderOptions& options) {
  Takes::Take take = takes(library, gesture, brisk);
  KeyFrame out;
  out.animation = std::move(take.animation);
  out.cameras = shot_cameras(avatar, out.animation, options);
  out.stroke = take.stroke;
  out.stroke_frame = std::clamp(static_cast<int>(std::lround(take.stroke * out.animation.fps)), 0,
                                out.animation.frames - 1);
  return out;
}

body::BonePositions positions(const avatar::Avatar& avatar, const std::vector<Eigen::Affine3f>& world) {
  body::BonePositions out;
  for (const motion::Bone bone : motion::all_bones())
    if (const auto node = avatar.humanoid.find(bone))
      out[static_cast<std::size_t>(bone)] =
          world[static_cast<std::size_t>(*node)].translation().cast<double>();
  return out;
}

body::Readability read_key_frame(const avatar::Avatar& avatar, const KeyFrame& key,
                                 text::SemanticKind kind, double aspect) {
  // The take's first frame is the motion's rest (the avatar's own rest may be a T-pose).
  const body::BonePositions rest = positions(avatar, avatar::frame_of(avatar, key.animation, 0).world);
  const body::BonePositions at =
      positions(avatar, avatar::frame_of(avatar, key.animation, key.stroke_frame).world);
  const render::Camera& camera = key.cameras[static_cast<std::size_t>(key.stroke_frame)];
  body::View view;
  view.view_projection = camera.view_projection().cast<double>();
  view.eye = camera.position.cast<double>();
  view.aspect = aspect;
  return body::read_pose(kind, body::active_hand(rest, at), at, view);
}

}  // namespace

std::vector<GestureReading> read_gestures(const avatar::Avatar& avatar,
                                          const body::GestureLibrary& library, render::Shot shot,
                                          double aspect, bool brisk) {
  avatar::require_humanoid(avatar);
  const Takes takes(avatar);
  render::RenderOptions options;
  options.shot = shot;
  options.height = 720;
  options.width = std::max(16, static_cast<int>(std::lround(720 * aspect)));
  std::vector<GestureReading> out;
  for (const body::Gesture& gesture : library.gestures) {
    if (!gesture.kind || *gesture.kind == text::SemanticKind::clip) continue;
    for (const bool form : {false, true}) {
      if (form && (!brisk || !library.brisk)) continue;
      const KeyFrame key = key_frame(avatar, takes, library, gesture, form, options);
      out.push_back({gesture.name, *gesture.kind, form, key.stroke,
                     read_key_frame(avatar, key, *gesture.kind, aspect)});
    }
  }
  return out;
}

std::vector<GestureStretch> gesture_skin_stretch(const avatar::Avatar& avatar,
                                                 const body::GestureLibrary& library, bool brisk) {
  avatar::require_humanoid(avatar);
  const Takes takes(avatar);
  std::vector<avatar::PosedMesh> rest, posed;
  avatar::pose_meshes(avatar, avatar::rest_frame(avatar), rest);
  std::vector<GestureStretch> out;
  for (const body::Gesture& gesture : library.gestures)
    for (const bool form : {false, true}) {
      if (form && (!brisk || !library.brisk || !gesture.kind)) continue;
      const avatar::AvatarAnimation animation = takes(library, gesture, form).animation;
      GestureStretch g{gesture.name, form, 0.0, {}};
      for (int f = 0; f < animation.frames; ++f) {
        avatar::pose_meshes(avatar, avatar::frame_of(avatar, animation, f), posed);
        const avatar::SkinStretch s = avatar::arm_skin_stretch(avatar, rest, posed);
        if (s.ratio > g.worst.ratio) {
          g.worst = s;
          g.time = f / animation.fps;
        }
      }
      out.push_back(std::move(g));
    }
  std::stable_sort(out.begin(), out.end(), [](const GestureStretch& a, const GestureStretch& b) {
    return a.worst.ratio > b.worst.ratio;
  });
  return out;
}

void render_gesture_sheet(const avatar::Avatar& avatar, const body::GestureLibrary& library,
                          const render::RenderOptions& options, int columns,
                          const std::filesystem::path& output) {
  render::check(options);
  avatar::require_humanoid(avatar);
  std::vector<const body::Gesture*> shown;
  for (std::size_t k = 0; k < text::kSemanticKindCount; ++k)
    for (const body::Gesture& gesture : library.gestures)
      if (gesture.kind && static_cast<std::size_t>(*gesture.kind) == k) {
        shown.push_back(&gesture);
        break;
      }
  if (shown.empty()) fail("{}: the gesture library has no semantic gestures to show", output.string());
  const Takes takes(avatar);
  const double aspect = static_cast<double>(options.width) / options.height;
  std::vector<KeyFrame> keys;
  std::vector<std::string> labels;
  for (const body::Gesture* gesture : shown) {
    keys.push_back(key_frame(avatar, takes, library, *gesture, false, options));
    const body::Readability r = read_key_frame(avatar, keys.back(), *gesture->kind, aspect);
    labels.push_back(fmt::format("{}: {}, {}", text::to_string(*gesture->kind), gesture->name,
                                 r.failures.empty() ? "reads" : "MISSES"));
  }
  render::ContactSheet sheet(options.width, options.height,
                             std::clamp(columns, 1, static_cast<int>(shown.size())), labels);
  const auto context = render::GlContext::create();
  render::AvatarRenderer renderer(avatar, options);
  std::vector<avatar::PosedMesh> posed;
  std::vector<std::uint8_t> rgba(renderer.frame_bytes());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const KeyFrame& key = keys[i];
    renderer.set_camera(key.cameras[static_cast<std::size_t>(key.stroke_frame)]);
    const avatar::AvatarFrame frame = avatar::frame_of(avatar, key.animation, key.stroke_frame);
    avatar::pose_meshes(avatar, frame, posed);
    renderer.render(frame, posed, rgba);
    sheet.place(static_cast<int>(i), rgba, options.width, options.height, 0, 0);
  }
  const render::Image& image = sheet.image();
  render::write_png(output, image.width, image.height, image.rgba, false);
}

}  // namespace orate::pipeline
