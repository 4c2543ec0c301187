// Articulation correction: a post-pass over any lip model's output that enforces what the phoneme
// timeline says the mouth must do.
//
//   auto lips = orate::face::coarticulate(speech, features, {});   // or a learned model's track
//   auto fixed = orate::face::correct_articulation(lips, speech, {});
//
// Rules, each over the phoneme's span (for bilabials and labiodentals widened to the two frames
// around its midpoint, so a phoneme shorter than a frame still gets whole frames), fading in and
// out over ramp_seconds (later rules win where they overlap):
//   silence      jaw, mouth and tongue relax to the rest pose with closed lips; the jaw moves only
//                with a slow breathing swing. Pauses fade in from the speech on either side.
//   rounding     W UW OW (and the other rounded vowels, less): mouthPucker and mouthFunnel at
//                least a minimum, spreading (mouthStretch, mouthSmile) at most a little.
//   labiodental  F V: lower lip to the upper teeth: mouthRollLower and mouthUpperUp raised,
//                jawOpen low, mouthLowerDown and mouthClose off.
//   bilabial     P B M: full closure: jawOpen within [bilabial_jaw_min, bilabial_jaw_max],
//                mouthClose = jawOpen (ARKit's lips meet), lips pressed, nothing parting them
//                (mouthLowerDown, mouthUpperUp, mouthFunnel at most lip_part_max, no tongue).
// Then everywhere: weights clamped to [0, 1] and mouthClose at most jawOpen (beyond it the lips
// pass through each other). Channels outside the jaw, mouth and tongue groups are never touched.
// Rules work on the phonemes' viseme classes, so every language of the inventory is covered.
#pragma once

#include "orate/face/face_track.hpp"
#include "orate/speech/speech_track.hpp"

namespace orate::face {

struct CorrectionOptions {
  bool bilabial = true;     // close the lips on P B M
  bool labiodental = true;  // lower lip to teeth on F V
  bool rounding = true;     // round on W UW OW and the other rounded vowels
  bool silence = true;      // rest pose with breathing in pauses

  double ramp_seconds = 0.05;          // fade into and out of a phoneme's rule; [0, 0.3]
  double bilabial_jaw_min = 0.06;      // [0, 0.3]: teeth a little apart behind closed lips
  double bilabial_jaw_max = 0.15;      // [bilabial_jaw_min, 0.5]
  double bilabial_press = 0.3;         // mouthPress at least this on P and B (M: half); [0, 1]
  double lip_part_max = 0.05;          // lip-parting shapes while closed at most; [0, 0.2]
  double labiodental_roll_lower = 0.5;  // mouthRollLower at least; [0, 1]
  double labiodental_upper_up = 0.15;  // mouthUpperUp at least; [0, 1]
  double labiodental_jaw_max = 0.12;   // jawOpen at most; [0, 0.5]
  double rounding_strength = 1.0;      // scales the rounding minima (docs/face.md); [0, 2]
  double silence_ramp_seconds = 0.15;  // relaxation into a pause from the speech; [0, 1]
  double breathing_amplitude = 0.02;   // jawOpen swing in pauses (lips stay closed); [0, 0.1]
  double breathing_period = 4.0;       // seconds per breath (15 a minute); [1, 20]
};

// Returns the corrected copy. The face track and the speech share one clock: frame i at
// face.start_time + i / face.fps is compared with phoneme times. A speech track without phonemes
// gets only the clamping rules. Throws orate::Error for options out of range or an invalid track.
FaceTrack correct_articulation(const FaceTrack& face, const speech::SpeechTrack& speech,
                               const CorrectionOptions& options = {});

}  // namespace orate::face
