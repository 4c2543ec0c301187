// Authored gestures realised as motion: each hand's key poses joined by minimum-jerk moves
// (the wrist's path, the hand's turn and the finger curls on one smooth time curve), strokes
// overshooting and settling, torso lean and twist, shoulder shrugs, head nods, shakes and tilts,
// breathing, weight shifts, spring-damped secondary motion of the hands and fingers, and seeded
// variation so repeats differ (docs/gestures.md).
//
//   const motion::Skeleton skeleton = motion::default_skeleton();
//   const motion::BoneMap bones = motion::map_bones(skeleton);
//   GestureSpace space(skeleton, bones);
//   RealisedGesture take = realise(space, library, library.gestures[0], {.seed = 3});
//   motion::write_bvh("stop_palm.bvh", take.clip);   // with take.start / end / stroke
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>
#include <optional>

#include "orate/body/gesture_library.hpp"
#include "orate/motion/skeleton.hpp"

namespace orate::body {

struct RealiseOptions {
  std::uint64_t seed = 0;
  bool vary = true;       // seeded amplitude (0.85-1.15), tempo (0.9-1.1), wrist jitter (2 cm) and
                          // a raised hand's drift through its holds
  bool mirror = false;    // the other hand does what the gesture's right hand does, and back
  bool breathe = true;    // the chest's breathing (the hands ride on it by a few millimetres)
  bool sway = true;       // the weight shifting between the feet (hips sway, feet planted)
  bool secondary = true;  // the hand's turn and fingers trail their keys through a damped spring
  double fps = 30.0;      // (0, 240]
  double lead_in = 0.3;   // seconds at rest before the preparation [0, 5]
  double tail = 0.3;      // seconds at rest after the last phase [0, 5]
  bool brisk = false;     // the library's brisk form (GestureLibrary::brisk; an error without one)
};

struct RealisedGesture {
  motion::Clip clip;  // on the gesture space's skeleton
  std::optional<text::SemanticKind> kind;
  double start = 0.0;   // the preparation's start, seconds into the clip
  double end = 0.0;     // the last phase's end
  double stroke = 0.0;  // the first stroke's apex (its end, the overshoot's peak)
};

// Throws orate::Error for options out of range.
RealisedGesture realise(const GestureSpace& space, const GestureLibrary& library,
                        const Gesture& gesture, const RealiseOptions& options = {});

struct TakeOptions {
  int variants = 2;         // takes per gesture [1, 20]: seeded, every second one mirrored
                            // (when the gesture is mirrorable); as many again of each semantic
                            // gesture's brisk form when the library has one
  std::uint64_t seed = 0;
  double fps = 30.0;
};

// The library realised on motion::default_skeleton() as takes for `orate motion-db build`:
// NAME_V.bvh (centimetres, as BVH files usually are), and NAME_brisk_V.bvh for the brisk form,
// each with a sidecar (.json) annotating a semantic gesture's segment and stroke
// (docs/motion-db.md), into `directory` (created; files of the same names are replaced). Returns the BVH paths. Throws orate::Error for bad options or an
// unwritable directory.
std::vector<std::filesystem::path> write_gesture_takes(const GestureLibrary& library,
                                                       const std::filesystem::path& directory,
                                                       const TakeOptions& options = {});

}  // namespace orate::body
