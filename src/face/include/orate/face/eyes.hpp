// Eyes: blinks with human statistics and gaze (eyeLook* channels), from the phrase timing.
//
//   orate::face::EyeOptions options;
//   options.seed = 3;
//   auto eyes = orate::face::animate_eyes(cues, lips, options);   // on the lips' frame grid
//   for (const auto& blink : eyes.blinks) ... blink.start, blink.duration
//
// Blinks (Bentivoglio et al. 1997: about 17 per minute at rest, more in conversation; 100-300 ms,
// both eyes): a spontaneous hazard (rest_blinks_per_minute in silence, speech_blinks_per_minute
// while speaking), plus a likely blink at each phrase boundary and after each large gaze shift,
// at least refractory_seconds and at most max_interval_seconds apart, sometimes doubled. Each
// closes over 30% of its duration and opens over the rest; its closure lands on a frame so every
// blink reaches eyeBlink = 1.
//
// Gaze: at the camera most of the time, with small saccades and a slow fixation drift around it;
// at phrase starts (more often before questions and after pauses: "thinking") the eyes turn away
// for 0.6-1.4 s and come back. Gaze angles are Live Link's: yaw > 0 towards the subject's right,
// pitch > 0 down, in radians; eyeLook* weights are the angle over kEyeYawRadians or
// kEyePitchRadians (fusion.hpp turns them back into the eye rotations).
#pragma once

#include <cstdint>
#include <vector>

#include "orate/face/face_cues.hpp"
#include "orate/face/face_track.hpp"

namespace orate::face {

// Eye rotation at eyeLook* weight 1, fitted on ../shared/data/face/livelink/alex_rom_3.csv
// (least squares of LeftEyeYaw on EyeLookInLeft - EyeLookOutLeft: 0.607 rad; right eye 0.603;
// LeftEyePitch on EyeLookDownLeft - EyeLookUpLeft: 0.556 rad).
inline constexpr double kEyeYawRadians = 0.6;
inline constexpr double kEyePitchRadians = 0.55;

struct EyeOptions {
  std::uint64_t seed = 0;
  double rest_blinks_per_minute = 17.0;        // spontaneous rate in silence; [0, 60]
  double speech_blinks_per_minute = 4.0;       // spontaneous rate while speaking; [0, 60]
  double boundary_blink_probability = 0.18;    // at each phrase end; [0, 1]
  double gaze_shift_blink_probability = 0.15;  // after each aversion or return; [0, 1]
  double double_blink_probability = 0.08;      // [0, 1]
  double min_blink_seconds = 0.1;              // [0.05, max_blink_seconds]
  double max_blink_seconds = 0.3;              // [min_blink_seconds, 1]
  double refractory_seconds = 1.2;  // least time between blink starts (doubles excepted); [0.2, 5]
  double max_interval_seconds = 6.0;   // longest time without a blink; [refractory_seconds, 60]
  double aversion_probability = 0.25;  // at a phrase start; [0, 1]
  double thinking_aversion_probability = 0.6;  // before a question, after a pause; [0, 1]
  double aversion_radians = 0.25;              // typical gaze aversion angle; [0, 0.6]
  double saccades_per_second = 1.2;            // small saccades around the fixation; [0, 5]
  double saccade_radians = 0.025;              // their typical size; [0, 0.2]
  double drift_radians = 0.008;                // fixation drift (standard deviation); [0, 0.1]
};

struct Blink {
  Seconds start = 0.0;
  double duration = 0.0;  // seconds, in [min_blink_seconds, max_blink_seconds]
  enum class Cause {
    spontaneous,
    phrase_boundary,
    gaze_shift,
    double_blink
  } cause = Cause::spontaneous;
};

struct GazeShift {
  Seconds start = 0.0;
  double duration = 0.0;          // the saccade
  double yaw = 0.0, pitch = 0.0;  // the new fixation, radians
  bool aversion = false;          // away from the camera (false: a small saccade or a return)
};

struct EyeAnimation {
  FaceTrack track;  // eyeBlink L/R and eyeLook* only; no rotations
  std::vector<Blink> blinks;
  std::vector<GazeShift> shifts;
};

// Throws orate::Error for options out of range.
EyeAnimation animate_eyes(const FaceCues& cues, const FaceTrack& grid,
                          const EyeOptions& options = {});

}  // namespace orate::face
