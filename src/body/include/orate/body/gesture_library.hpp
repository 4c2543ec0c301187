// The authored gesture library: gestures as readable data (docs/gestures.md), in phases
// (preparation, stroke, hold, retraction) whose key poses place the hands in the gesture space.
//
//   orate::body::GestureLibrary library = orate::body::load_gesture_library("gestures.json");
//   for (const auto& gesture : library.gestures) use(gesture.name, gesture.kind);
//
//   {"format": "orate-gestures", "version": 1,
//    "rest": {"left": {"wrist": "low side close", "palm": "inward", "shape": "relaxed"},
//             "right": {...}},
//    "gestures": [
//      {"name": "stop_palm", "kind": "stop",
//       "phases": [
//         {"phase": "preparation", "seconds": 0.35,
//          "right": {"wrist": "chest near near", "palm": "forward", "shape": "open"}},
//         {"phase": "stroke", "seconds": 0.2, "overshoot": 0.15,
//          "right": {"wrist": "chest near far", "palm": "forward", "shape": "open"}},
//         {"phase": "hold", "seconds": 0.4},
//         {"phase": "retraction", "seconds": 0.5}]}],
//    "brisk": {"movement": 0.6, "hold": 0.25, "amplitude": 0.7}}
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "orate/body/gesture_pose.hpp"
#include "orate/text/tags.hpp"

namespace orate::body {

inline constexpr std::string_view kGestureFormat = "orate-gestures";
inline constexpr int kGestureVersion = 1;

enum class PhaseKind { preparation, stroke, hold, retraction };
enum class HeadMove { none, nod, shake, tilt };

// The torso and shoulders at a key: degrees of forward lean (negative: back), of twist towards
// the subject's left (negative: right) and of shoulder shrug.
struct BodyPose {
  double lean = 0.0;   // [-30, 30]
  double twist = 0.0;  // [-45, 45]
  double shrug = 0.0;  // [0, 30]
};

struct GesturePhase {
  PhaseKind kind = PhaseKind::stroke;
  double seconds = 0.3;  // (0, 5]
  // The key pose each hand reaches at the phase's end; unset: the hand keeps its last one (a
  // retraction's unset hands go back to rest).
  std::optional<HandPose> left, right;
  // Strokes: the wrist travels past its target by this share of the stroke's path, then settles
  // back in 0.12 s; [0, 0.5].
  double overshoot = 0.0;
  // A head movement over the phase: a nod (down and up twice), a shake (left, right, twice) or a
  // tilt towards the right shoulder and back, of this many degrees; [0, 45].
  HeadMove head = HeadMove::none;
  double head_degrees = 0.0;
  // The torso and shoulders reached at the phase's end; unset: kept (back to upright in a
  // retraction). The hands' targets move with the chest.
  std::optional<BodyPose> body;
};

struct Gesture {
  std::string name;
  std::optional<text::SemanticKind> kind;  // unset: a beat gesture
  std::vector<GesturePhase> phases;        // at least one stroke
  // Whether the other hand may do it mirrored ("mirror": false for left and right, whose
  // meaning a mirror would swap).
  bool mirrorable = true;
};

// The quick, small form in which every semantic gesture is also performed, for words that come
// close together: the preparation, stroke and retraction take `movement` of their time, holds
// `hold` of theirs, and each key lies `amplitude` as far from rest.
struct BriskForm {
  double movement = 0.6;   // [0.3, 1]
  double hold = 0.25;      // [0.1, 1]
  double amplitude = 0.7;  // [0.5, 1]
};

struct GestureLibrary {
  std::filesystem::path source;
  HandPose rest_left, rest_right;  // where the hands wait between gestures
  std::vector<Gesture> gestures;
  std::optional<BriskForm> brisk;  // unset: the semantic gestures have no brisk form
};

// Throws orate::Error naming `source` and the gesture, phase and field at fault: unknown
// fields, kinds, phases, wrist tokens, palms or shapes, durations out of range, a gesture
// without a stroke, a repeated gesture name.
GestureLibrary parse_gesture_library(std::string_view json_text, std::string_view source);
GestureLibrary load_gesture_library(const std::filesystem::path& path);

}  // namespace orate::body
