// `orate eval body`: how well body motion follows its speech (and its text), with the metrics of
// orate::body (docs/body-eval.md) on a motion clip and the speech it was made for.
//
//   BodyEvalInput input;
//   input.motion = orate::motion::read_bvh("body.bvh");
//   input.speech = orate::pipeline::speech_rhythm(features, audio.duration());
//   input.plan = read_body_plan(performance_json);       // optional: joins, cues, gestures
//   BodyEvalReport report = orate::pipeline::evaluate_body(input);
//   std::cout << format_report(report);
//
// Works on any motion: synthesised by orate (with its plan: roughness and coverage too) or real
// mocap against its own audio (the human reference).
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "orate/audio/features.hpp"
#include "orate/body/evaluate.hpp"
#include "orate/body/readability.hpp"
#include "orate/motion/skeleton.hpp"

namespace orate::pipeline {

// What a performance says about its body motion: slot boundaries, the text's semantic tags with
// their keyword strokes, and the gestures performed with their strokes.
struct BodyPlanSummary {
  std::vector<double> joins;  // seconds: transitions (not a take's consecutive nodes)
  std::vector<body::SemanticCue> tags;             // timed semantic tags with a gesture kind
  int fallback_tags = 0;  // tags whose kind the database lacks (beat_fallback): not counted
  int unstressed_tags = 0;  // pronouns left to the rhythm (unstressed_pronouns): not counted
  std::vector<body::PerformedGesture> gestures;    // semantic nodes of the plan
  std::vector<std::string> node_kinds;  // every planned node's kind ("beat" or a semantic kind)
};

// The share of each kind among the planned nodes, largest first (ties by name).
struct KindShare {
  std::string kind;
  int nodes = 0;
  double share = 0.0;
};

struct BodyEvalInput {
  motion::Clip motion;
  body::SpeechRhythm speech;
  std::optional<BodyPlanSummary> plan;  // roughness and semantic coverage need it
  std::optional<motion::Clip> other;    // another seed's motion: diversity
  body::BodyEvalOptions options;
  // A user bone map for the motion's skeleton (motion::read_bone_map); empty: the rig tables.
  std::vector<motion::BoneAssignment> bone_map;
  std::string bone_map_source = "the bone map";
  std::string motion_source = "the motion";  // names the motion in bone map errors
};

struct BodyEvalReport {
  double duration = 0.0;
  int frames = 0;
  double fps = 0.0;
  body::RhythmScores rhythm;
  body::FootSkating skating;
  body::StillWhileSpeaking still;
  body::AngularMotion turning;
  body::RestAtEnds rest;
  double frozen_seconds = 2.0;  // the options' frozen_seconds the stretches were counted with
  std::optional<body::RoughnessScores> roughness;
  std::optional<body::SemanticCoverage> coverage;
  std::vector<KindShare> kinds;  // with a plan
  // With a plan: its semantic gestures read from the front, kind by kind (body::gesture_readability).
  std::vector<body::KindReadability> readability;
  int fallback_tags = 0;
  int unstressed_tags = 0;
  std::optional<body::DiversityScores> diversity;
};

// Speech onsets (features.onsets within [0, duration]) and the RMS envelope at the features'
// frame rate.
body::SpeechRhythm speech_rhythm(const audio::Features& features, double duration);

// From a performance JSON (orate animate -o perf.json, docs/timeline-json.md): throws
// orate::Error naming `source` when it has no "body" object or the plan is malformed.
BodyPlanSummary read_body_plan(const nlohmann::json& performance, const std::string& source);

// Throws orate::Error from the metrics (e.g. a clip and speech of different lengths) and when the
// motion's skeleton has no mappable humanoid bones.
BodyEvalReport evaluate_body(const BodyEvalInput& input);

// Several lines for a terminal, and the same as JSON.
std::string format_report(const BodyEvalReport& report);
nlohmann::ordered_json to_json(const BodyEvalReport& report);

}  // namespace orate::pipeline
