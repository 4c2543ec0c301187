// The rhythmic upper face: brows, eye squint and widening, cheek squint, following the speech's
// prosody and the text's intentions. One interface, two models: the prosody-driven one here and
// the paper's learned one (audio encoder + motion-history encoder + transformer decoder,
// LearnedUpperFace in upper_face_model.hpp).
//
//   orate::face::ProsodyUpperFace model;                    // needs no training data
//   orate::face::UpperFaceInput input{speech, features, cues, lips, /*seed=*/3};
//   orate::face::FaceTrack upper = model.animate(input);    // on the lips' frame grid
//
// The prosody model (docs/face.md, "Upper face"):
// - brow raises (browInnerUp, browOuterUp L/R) on the most prominent pitch accents of each
//   phrase and on every emphasised word, amplitude from the accent's strength and pitch height;
// - brow lowering (browDown L/R) on low and falling pitch (phrase-final falls) and, under anger
//   or disgust, accents lower the brows instead of raising them; sadness and fear keep the inner
//   raise and drop the outer;
// - eye and cheek squint during happiness (squint with smiles), eye widening on raises under
//   surprise or fear;
// - per-sentence gain, side asymmetry, timing and a slow brow drift drawn from the seed, so no two
//   sentences move the same and another seed gives another valid motion.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "orate/audio/features.hpp"
#include "orate/face/face_cues.hpp"
#include "orate/face/face_track.hpp"
#include "orate/speech/speech_track.hpp"

namespace orate::face {

struct UpperFaceInput {
  const speech::SpeechTrack& speech;
  const audio::Features& features;
  const FaceCues& cues;
  const FaceTrack& grid;  // the frame grid to animate on (fps, start_time, frame_count)
  std::uint64_t seed = 0;
};

// The channels an upper-face model writes: brows, eyeSquint L/R, eyeWide L/R, cheekSquint L/R.
std::span<const BlendShape> upper_face_channels();

class UpperFaceModel {
 public:
  virtual ~UpperFaceModel() = default;
  virtual std::string_view name() const = 0;
  // A track on input.grid's frames writing only upper_face_channels(), each weight in [0, 1],
  // no rotations. The same input and seed give the same track.
  virtual FaceTrack animate(const UpperFaceInput& input) const = 0;
};

struct ProsodyUpperFaceOptions {
  double raise_gain = 0.45;            // browInnerUp at the strongest accent; [0, 1]
  double emphasis_gain = 0.55;         // raise on an emphasised word; [0, 1]
  double raise_probability = 0.6;      // chance that a further prominent accent raises; [0, 1]
  double raise_spacing_seconds = 0.7;  // least time between two raises; [0.2, 5]
  double lowering_gain = 0.25;         // browDown on low / falling pitch; [0, 1]
  double negative_lowering =
      0.6;                   // share of a raise turned into lowering under anger/disgust; [0, 1]
  double squint_gain = 0.3;  // eyeSquint at happiness intensity 1; [0, 1]
  double asymmetry = 0.25;   // largest left/right difference, as a share; [0, 0.5]
  double variation = 0.25;   // per-sentence gain spread, as a share; [0, 0.5]
  double drift = 0.04;       // amplitude of the slow brow drift; [0, 0.2]
};

class ProsodyUpperFace final : public UpperFaceModel {
 public:
  // Throws orate::Error for options out of range.
  explicit ProsodyUpperFace(const ProsodyUpperFaceOptions& options = {});
  std::string_view name() const override { return "prosody"; }
  FaceTrack animate(const UpperFaceInput& input) const override;

 private:
  ProsodyUpperFaceOptions options_;
};

}  // namespace orate::face
