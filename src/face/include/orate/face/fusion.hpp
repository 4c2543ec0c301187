// Fusion of the face layers into one FaceTrack: lips, rhythmic upper face, intention
// expressions, eyes, and the head rotation of the body when there is one.
//
//   orate::face::FaceLayers layers{.upper = upper, .expressions = expressions, .eyes = eyes.track};
//   orate::face::FaceTrack face = orate::face::fuse_face(lips, speech, layers, {});
//
// Rules (docs/face.md, "Fusion"):
// - while speaking, the lips own the jaw and the mouth-shaping channels (lip_owned()): an
//   expression's weight on them fades out over speech_ramp_seconds into speech, so an expression
//   may open the mouth in a pause but never opens a closed bilabial; the other mouth channels
//   (smile, frown, dimple, stretch, shrug, mouthLeft/Right) add on top of the lips;
// - the upper-face, expression and gaze layers add per channel and are clamped to [0, 1];
//   eyeBlink combines as 1 - (1 - expression)(1 - blink), so a blink always shuts the eye;
// - smoothing: each added layer's per-channel rate is limited (upper_rate, gaze_rate; a
//   symmetric slew limit that removes pops and single-frame spikes) before it meets the lips,
//   which are left exactly as the lip model made them; eyeBlink closes at any speed and opens at
//   most blink_open_rate;
// - rotations: the head's yaw/pitch/roll when given, the eyes' yaw and pitch from the final
//   eyeLook* weights (kEyeYawRadians, kEyePitchRadians), rolls 0.
#pragma once

#include <span>
#include <vector>

#include "orate/face/face_track.hpp"
#include "orate/speech/speech_track.hpp"

namespace orate::face {

struct FaceLayers {
  FaceTrack upper;          // UpperFaceModel::animate, or empty (no frames)
  FaceTrack expressions;    // render_expressions, or empty
  FaceTrack eyes;           // animate_eyes().track, or empty
  std::vector<float> head;  // 3 per frame (head yaw, pitch, roll, Live Link radians), or empty
};

struct FusionOptions {
  double speech_ramp_seconds = 0.15;  // expressions leave the lip-owned channels; [0, 1]
  double upper_rate = 4.0;  // most change per second of upper-face/expression weights; [0.5, 100]
  double gaze_rate = 9.0;   // most change per second of eyeLook* weights; [0.5, 100]
  double blink_open_rate = 10.0;  // most decrease per second of eyeBlink; [0.5, 100]
};

// The channels the lips own while speaking: jaw, mouthClose, funnel, pucker, rolls, press,
// lowerDown, upperUp, tongueOut.
std::span<const BlendShape> lip_owned_channels();
bool lip_owned(BlendShape shape);

// Throws orate::Error for options out of range or a layer on another frame grid (fps,
// start_time or frame count differ from the lips'), or a head curve of the wrong size.
FaceTrack fuse_face(const FaceTrack& lips, const speech::SpeechTrack& speech,
                    const FaceLayers& layers, const FusionOptions& options = {});

// The share of each frame of `grid` spent speaking: 1 inside non-silent phonemes, falling
// linearly to 0 over ramp_seconds into silence.
std::vector<float> speaking_weight(const FaceTrack& grid, const speech::SpeechTrack& speech,
                                   double ramp_seconds);

}  // namespace orate::face
