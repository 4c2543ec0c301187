// The body stage: the analysed speech and text to a gesture performance from a motion database
// (retrieval over the motion graph, then synthesis; docs/motion-db.md).
//
//   auto analysis = orate::pipeline::analyze(request);
//   auto db = orate::body::load_motion_database("gestures.omdb");
//   orate::pipeline::BodyOptions options;
//   options.retrieval.seed = 3;
//   orate::pipeline::BodyPerformance body = orate::pipeline::animate_body(analysis, db, options);
//   orate::motion::write_bvh("body.bvh", body.clip);
//
// What the body follows:
// - meaning: every timed semantic tag of the text becomes a cue whose stroke is the tag's stroke
//   time (the keyword's stressed vowel); a kind the database lacks is performed as a beat gesture
//   (retrieval warns and lists it in plan.fallback_cues);
// - rhythm: speech_envelope() of the audio features at the database frame rate, and the speech
//   onsets, where strokes should land.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "orate/audio/features.hpp"
#include "orate/body/motion_database.hpp"
#include "orate/body/retrieval.hpp"
#include "orate/body/synthesis.hpp"
#include "orate/motion/skeleton.hpp"
#include "orate/pipeline/analyze.hpp"

namespace orate::pipeline {

struct BodyOptions {
  body::RetrievalOptions retrieval;
  body::SynthesisOptions synthesis;  // frame_rate 0: the face's (analysis features) frame rate
  // Continue a previous performance's motion (the live server's chunks): its last two frames at
  // the output frame rate; with retrieval.start_node the node that played them (synthesis.hpp).
  std::optional<body::SynthesisContinuation> continuation;
};

// Where a planned node's motion comes from, resolved against the database.
struct NodeSource {
  std::string take;                       // the take's source file, relative to the build folder
  int first_frame = 0, end_frame = 0;     // played take frames at the database frame rate
  std::optional<text::SemanticKind> kind;  // nullopt: beat / idle motion
  double stroke = 0.0;                    // the node's stroke in the speech, seconds
};

struct BodyPerformance {
  double database_fps = 30.0;
  body::RetrievalPlan plan;
  std::vector<NodeSource> sources;      // per plan node
  std::vector<body::SemanticCue> cues;  // plan.nodes[i].cue indexes these
  std::vector<std::size_t> cue_tags;    // per cue: its index in Analysis::semantic
  // Tags left to the rhythm: self and you pronouns the speech does not stress (semantic_cues).
  std::vector<std::size_t> unstressed_tags;
  // On the database skeleton; at the face's frame rate (synthesis.frame_rate 0) it has the
  // face's frame count (the last pose held for the frame at the very end).
  motion::Clip clip;
  motion::BoneMap bones;  // the clip's humanoid bones: the database's map (a user's bone map too)
};

// `body.bones`, or when it maps nothing (a performance put together by hand) the clip's bones
// by the rig tables (throws orate::Error when they cannot map it).
motion::BoneMap body_bones(const BodyPerformance& body);

// Rhythm envelope of speech for retrieval, one value per frame at `frame_rate` over
// round(duration * frame_rate) frames: the RMS loudness (normalised by its 95th percentile,
// capped at 2) plus a 60 ms Gaussian bump per prosodic accent scaled by its strength, smoothed
// over 0.1 s and gated to zero where the frame's RMS is more than 40 dB below the loudest
// frame's (silence), so that pauses get idle motion. (Spectral-flux onset strength instead of
// loudness matched the motion's strength worse: docs/benchmarks.md, "Body acceptance".) Throws
// orate::Error on a non-positive frame rate or duration.
std::vector<float> speech_envelope(const audio::Features& features, double frame_rate,
                                   double duration);

// The cues of the analysis's timed semantic tags (markup clips included; retrieval performs them
// as beat gestures until the database can name clips), with each cue's index in
// Analysis::semantic in `tags` when given. A self or you pronoun gets a cue only where the speech
// stresses it (its word carries an accent of at least 0.35 and 0.8 of the strongest within 1 s)
// or markup asks for it; the others are left to the rhythm, their indices in `unstressed`: a
// hand on the chest at every "we" and a point at every "you" reads as a tic.
std::vector<body::SemanticCue> semantic_cues(const Analysis& analysis,
                                             std::vector<std::size_t>* tags = nullptr,
                                             std::vector<std::size_t>* unstressed = nullptr);

// Throws orate::Error from retrieval or synthesis (options out of range, an unusable database).
BodyPerformance animate_body(const Analysis& analysis, const body::MotionDatabase& db,
                             const BodyOptions& options = {});

// The plan as JSON: database frame rate, and per node its index, source file, frame range in the
// take (at the database frame rate), kind ("beat" for beat/idle motion), slot start/end, warp,
// unweighted costs and the cue it performs (index into "semantic" of the timeline, with kind and
// word). Also the total cost, the cues performed as beat gestures and the unstressed pronouns
// left to the rhythm ("unstressed_pronouns": indices into "semantic").
nlohmann::ordered_json plan_json(const BodyPerformance& body, const Analysis& analysis);

}  // namespace orate::pipeline
