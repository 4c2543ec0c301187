// Lip sync without a learned model: a coarticulation model over the phoneme timeline, and an
// audio-only fallback for speech without a transcript.
//
//   auto speech = orate::speech::synthesize("Bob bought a pump.", {});
//   auto features = orate::audio::extract_features(speech.audio, {});     // 30 fps
//   auto lips = orate::face::coarticulate(speech, features, {});          // FaceTrack, 30 fps
//   auto fixed = orate::face::correct_articulation(lips, speech, {});      // articulation.hpp
//
//   auto heard = orate::face::coarticulate_audio(features, {});           // no phonemes at all
//
// coarticulate() works for any language of the canonical inventory: every phoneme becomes a
// gesture with targets on nine articulatory parameters (jaw opening, lip closure, lip press,
// funnel, pucker, spread, lower-lip tuck, lip parting, tongue) taken from its viseme class, and
// Cohen-Massaro dominance functions blend neighbouring gestures, so a rounded vowel rounds the
// consonants before it and a bilabial closes the lips on the vowels around it. As in JALI, the
// jaw and the lips are separate: the jaw's amplitude follows the loudness of the speech
// (audio::Features::rms), the lip shape follows the phonemes. Time constants adapt to the local
// speech rate. Only the jaw, mouth and tongue channels are written; the rest stay 0. Each frame
// looks at most `max_reach_seconds` ahead, so phrases can be animated as they stream.
// docs/face.md lists the targets, the dominance parameters and where they come from.
#pragma once

#include "orate/audio/features.hpp"
#include "orate/face/face_track.hpp"
#include "orate/speech/speech_track.hpp"

namespace orate::face {

// How loudness scales the jaw: the loud reference (95th percentile of the speech frames' RMS in
// dB) opens the jaw gain_max times its phoneme target, speech range_db below it gain_min times.
struct JawLoudness {
  double gain_min = 0.5;   // [0, 2]
  double gain_max = 1.3;   // [gain_min, 2]
  double range_db = 30.0;  // [6, 80]
};

struct CoarticulationOptions {
  double fps = 0.0;  // output rate; 0 = the features' rate (30 when there are no features); (0, 1000]
  JawLoudness jaw;
  double lip_strength = 1.0;    // scales lip shapes (press, funnel, pucker, spread, tuck, parting); [0, 2]
  double coarticulation = 1.0;  // scales how far gestures spread into their neighbours; [0.25, 4]
  // Exponent of the speech-rate scaling of the dominance time constants: 0 keeps them fixed,
  // 1 scales them fully with the local phoneme duration. [0, 1]
  double rate_adaptation = 0.5;
  // The mouth leads the sound: gestures start this much before their acoustic segment. [0, 0.1]
  double lead_seconds = 0.02;
  // Furthest a gesture reaches in time (its dominance tapers to 0 there): bounds the lookahead.
  // [0.1, 0.5]
  double max_reach_seconds = 0.5;
};

// Throws orate::Error for options out of range or a timeline that check_track() refuses. A track
// without phonemes (audio without a transcript) is animated from the features alone, as
// coarticulate_audio(). Features without frames leave the jaw at its phoneme targets (gain 1).
FaceTrack coarticulate(const speech::SpeechTrack& speech, const audio::Features& features,
                       const CoarticulationOptions& options = {});

struct AudioLipOptions {
  double fps = 0.0;  // output rate; 0 = the features' rate; (0, 1000]
  JawLoudness jaw;
  double jaw_scale = 0.55;         // jawOpen at the loud reference before the gain; [0, 1]
  double lip_strength = 1.0;       // scales the spectral lip shapes; [0, 2]
  double lead_seconds = 0.04;      // the mouth leads the sound by this much; [0, 0.2]
  double silence_db = -50.0;       // frames quieter than this (dBFS) are silence; [-90, -20]
  double smoothing_seconds = 0.03; // Gaussian smoothing of the parameter curves (sigma); [0, 0.1]
  // The mel range the features were computed with (audio::FeatureOptions' defaults), to find
  // the frequency of each band.
  double mel_fmin = 20.0;
  double mel_fmax = 7600.0;
};

// Jaw from loudness; rounding and spreading from the spectrum of voiced frames (a low or high
// spectral centroid relative to the speaker's mean), spread and parted lips on fricatives (most
// energy above 4 kHz), a partial lip closure in the short loudness dips of stop consonants, and
// the rest pose in silence. Needs log-mel features (n_mels >= 8).
FaceTrack coarticulate_audio(const audio::Features& features, const AudioLipOptions& options = {});

}  // namespace orate::face
