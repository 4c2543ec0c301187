// The built-in (or a user's) semantic gestures as a viewer sees them on an avatar: each realised,
// retargeted onto the avatar, and read at its stroke from the camera a video of it would have
// (the shot framed from the take's motion; body::read_pose's criteria, docs/gestures.md,
// "Reading from the camera"). `orate gestures sheet` draws them.
//
//   auto library = orate::pipeline::builtin_gesture_library();
//   for (const auto& g : orate::pipeline::read_gestures(avatar, library, orate::render::Shot::upper, 16.0 / 9))
//     if (!g.reading.failures.empty()) fmt::print("{}\n", g.reading.failures.front());
//   orate::pipeline::render_gesture_sheet(avatar, library, options, 4, "sheet.png");
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "orate/avatar/avatar.hpp"
#include "orate/avatar/posing.hpp"
#include "orate/body/gesture_library.hpp"
#include "orate/body/readability.hpp"
#include "orate/render/avatar_renderer.hpp"

namespace orate::pipeline {

struct GestureReading {
  std::string gesture;  // its name in the library
  text::SemanticKind kind = text::SemanticKind::one;
  bool brisk = false;   // the library's brisk form of it
  double stroke = 0.0;  // seconds into its take
  body::Readability reading;
};

// Every semantic gesture of the library (as authored: not mirrored, no seeded variation; with
// `brisk` its brisk form as well), realised on motion::default_skeleton(), put on the avatar and
// read at its stroke from the shot's camera for an image of `aspect`. Throws orate::Error for an
// avatar without a humanoid skeleton or the bones the criteria need.
std::vector<GestureReading> read_gestures(const avatar::Avatar& avatar,
                                          const body::GestureLibrary& library, render::Shot shot,
                                          double aspect, bool brisk = false);

// The skin's worst stretch at the forearms and wrists (avatar::arm_skin_stretch) through every
// frame of every gesture of the library, beats too (as read_gestures realises them; with
// `brisk` the brisk forms too), worst first.
struct GestureStretch {
  std::string gesture;
  bool brisk = false;
  double time = 0.0;  // seconds into its take, where it is worst
  avatar::SkinStretch worst;
};
std::vector<GestureStretch> gesture_skin_stretch(const avatar::Avatar& avatar,
                                                 const body::GestureLibrary& library, bool brisk);

// A PNG contact sheet: the first gesture of each semantic kind the library has, at its stroke,
// one tile of `options`' size (its shot) each, labelled with the kind, the gesture and "reads" or
// what it misses. Needs no current GlContext (makes its own). Throws orate::Error for bad
// options, a library without semantic gestures or an unwritable output (nothing is left there).
void render_gesture_sheet(const avatar::Avatar& avatar, const body::GestureLibrary& library,
                          const render::RenderOptions& options, int columns,
                          const std::filesystem::path& output);

}  // namespace orate::pipeline
