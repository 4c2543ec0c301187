// Text and/or speech to a performance: the analysed timeline plus the animation curves.
//
//   orate::pipeline::AnimateRequest request;
//   request.analyze.text = "Hello, I have three ideas.";
//   auto performance = orate::pipeline::animate(request);
//   orate::face::write_livelink_csv("face.csv", performance.face);
//
// The face is the coarticulation lip model with articulation correction (docs/face.md); audio
// without words (no transcript, not English) drives the lips from the audio alone. With a motion
// database the performance also has body motion (body.hpp) at the same frame rate:
//
//   auto db = orate::body::load_motion_database("gestures.omdb");
//   request.motion_database = &db;
//   auto performance = orate::pipeline::animate(request);
//   orate::motion::write_bvh("body.bvh", performance.body->clip);
#pragma once

#include <optional>

#include "orate/face/articulation.hpp"
#include "orate/face/coarticulation.hpp"
#include "orate/pipeline/analyze.hpp"
#include "orate/pipeline/body.hpp"

namespace orate::pipeline {

struct AnimateRequest {
  AnalyzeRequest analyze;  // its features.fps is the animation frame rate (default 30)
  face::CoarticulationOptions lips;
  face::AudioLipOptions audio_lips;
  face::CorrectionOptions correction;
  const body::MotionDatabase* motion_database = nullptr;  // null: no body motion
  BodyOptions body;
};

struct Performance {
  Analysis analysis;
  face::FaceTrack face;  // ARKit-52 weights at the animation frame rate
  std::optional<BodyPerformance> body;  // with a motion database
};

Performance animate(const AnimateRequest& request);

// The timeline JSON (to_json of the analysis) with a "face" object: fps, the 52 channel names in
// ARKit order, and one array of 52 weights per frame; with body motion, a "body" object: fps,
// frame count, joint count and the retrieval plan (plan_json).
nlohmann::ordered_json to_json(const Performance& performance, const JsonOptions& options = {});

}  // namespace orate::pipeline
