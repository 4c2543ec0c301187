// Text and/or speech to a performance: the analysed timeline plus the animation curves.
//
//   orate::pipeline::AnimateRequest request;
//   request.analyze.text = "Hello, I have three ideas.";
//   auto performance = orate::pipeline::animate(request);
//   orate::face::write_livelink_csv("face.csv", performance.face);
//
// The lips are the learned lip model when weights are available, else the coarticulation model
// (request.lip_model chooses), with articulation correction (docs/face.md); audio without words
// (no transcript, not English) drives the lips from the audio alone. On top of the
// lips come the rhythmic upper face, eyes and intention expressions, fused into one track
// (animate_face, FaceOptions; request.face.seed = 3 gives another valid face). With a motion
// database the performance also has body motion (body.hpp) at the same frame rate, and the
// face's head rotations follow the body's head:
//
//   auto db = orate::body::load_motion_database("gestures.omdb");
//   request.motion_database = &db;
//   auto performance = orate::pipeline::animate(request);
//   orate::motion::write_bvh("body.bvh", performance.body->clip);
#pragma once

#include <optional>
#include <vector>

#include "orate/face/articulation.hpp"
#include "orate/face/coarticulation.hpp"
#include "orate/face/lip_model.hpp"
#include "orate/face/expression.hpp"
#include "orate/face/eyes.hpp"
#include "orate/face/fusion.hpp"
#include "orate/face/upper_face.hpp"
#include "orate/pipeline/analyze.hpp"
#include "orate/pipeline/body.hpp"

namespace orate::pipeline {

// The face beyond the lips (docs/face.md): rhythmic upper face, eyes, intention expressions,
// fused with the lips into Performance::face.
struct FaceOptions {
  std::uint64_t seed = 0;  // same seed, same face; another seed, another valid face
  face::ProsodyUpperFaceOptions upper;
  face::EyeOptions eyes;                // its seed is replaced by `seed`
  face::ExpressionOptions expressions;  // its seed is replaced by `seed`
  face::FusionOptions fusion;
  const face::ExpressionLibrary* library = nullptr;   // null: the built-in library
  const face::UpperFaceModel* upper_model = nullptr;  // null: face::ProsodyUpperFace(upper)
};

// Which lip model animates the mouth (docs/face.md): the coarticulation model (audio-only variant
// without a transcript), the learned model (face/lip_model.hpp), or automatic: the learned model
// when weights are available (AnimateRequest::learned_lips, else default_lip_model()), the
// coarticulation model otherwise.
enum class LipModelChoice { coarticulation, learned, automatic };

struct AnimateRequest {
  AnalyzeRequest analyze;  // its features.fps is the animation frame rate (default 30)
  LipModelChoice lip_model = LipModelChoice::automatic;
  const face::LipModel* learned_lips = nullptr;  // null: default_lip_model()
  face::CoarticulationOptions lips;
  face::AudioLipOptions audio_lips;
  face::CorrectionOptions correction;
  const body::MotionDatabase* motion_database = nullptr;  // null: no body motion
  BodyOptions body;
  FaceOptions face;
};

struct Performance {
  Analysis analysis;
  face::FaceTrack face;  // ARKit-52 weights at the animation frame rate, with the 9 rotations
  face::FaceTrack lips;  // the lip model's track before fusion
  std::vector<face::PlacedExpression> expressions;
  std::vector<face::Blink> blinks;
  std::optional<BodyPerformance> body;  // with a motion database
};

Performance animate(const AnimateRequest& request);

// The lips alone, on the analysis' feature grid: the chosen model, then articulation correction
// when the speech has phonemes. Throws orate::Error when the learned model is asked for and no
// weights are available.
face::FaceTrack animate_lips(const Analysis& analysis, const AnimateRequest& request);

// The default weights, loaded once: the file ORATE_LIP_MODEL names, else the committed
// assets/models/lips.olip compiled into the binary (so an installed orate needs no asset
// folder). A missing or unloadable ORATE_LIP_MODEL file throws.
const face::LipModel* default_lip_model();

// The face of a performance from its analysis and lips (and the body's head, when given):
// upper face, eyes and expressions fused with the lips. animate() calls it.
struct FacePerformance {
  face::FaceTrack face;
  std::vector<face::PlacedExpression> expressions;
  std::vector<face::Blink> blinks;
};
FacePerformance animate_face(const Analysis& analysis, const face::FaceTrack& lips,
                             const BodyPerformance* body, const FaceOptions& options);

// What the face layers read from the analysis: timed phrases (questions marked on a question's
// last phrase), timed intentions, emphasis and "yes" strokes, pauses (gaps of 0.25 s or more
// between phrases).
face::FaceCues face_cues(const Analysis& analysis);

// The head's rotation relative to the chest (upper chest when the skeleton has one, else chest,
// else spine), as the delta from the rest pose, in the character's heading frame (from the rest
// pose: +Y up, +Z facing): 3 values per face frame, Live Link radians: yaw > 0 turns towards the
// subject's right, pitch > 0 nods down, roll > 0 tilts towards the right shoulder. Frame f is the
// clip sampled at grid.frame_time(f). Throws orate::Error when the skeleton's bones cannot be
// mapped (motion::map_bones).
std::vector<float> head_rotations(const motion::Clip& clip, const face::FaceTrack& grid);
// The same with the clip's bone map given (a database built with a user's bone map).
std::vector<float> head_rotations(const motion::Clip& clip, const motion::BoneMap& bones,
                                  const face::FaceTrack& grid);

// The timeline JSON (to_json of the analysis) with a "face" object: fps, the 52 channel names in
// ARKit order, one array of 52 weights per frame, the 9 rotation names and one array of 9
// rotations per frame, the placed expressions (name, group, intensity, start, apex, release,
// end, forced, conversational) and the blinks (start, duration, cause); with body motion, a "body" object: fps,
// frame count, joint count and the retrieval plan (plan_json).
nlohmann::ordered_json to_json(const Performance& performance, const JsonOptions& options = {});

}  // namespace orate::pipeline
