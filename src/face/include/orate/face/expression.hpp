// The intention expression library (assets/expressions.json, schema in docs/expressions.md):
// authored ARKit-52 poses with an onset, apex, hold and offset, grouped by intention tag and by
// conversational function, and their placement on a speech's timeline.
//
//   const auto& library = orate::face::default_expression_library();   // built into the binary
//   auto other = orate::face::load_expression_library("my_expressions.json");
//   auto placed = orate::face::place_expressions(library, cues, {.seed = 7});
//   orate::face::FaceTrack layer = orate::face::render_expressions(library, placed, grid);
//
// Placement: one expression per cue (the intentions, plus conversational cues), of the cue's group,
// never the group's previous one (seeded choice among the others); intensity = the cue's, varied by
// up to intensity_variation (forced cues exactly); the apex falls inside the cue's span, the hold
// lasts to its end (at least the authored hold) unless the next expression takes over, and the
// offset follows.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "orate/face/face_cues.hpp"
#include "orate/face/face_track.hpp"

namespace orate::face {

struct Expression {
  std::string name;                                    // unique in the library
  std::string group;                                   // an intention tag or a conversational group
  double onset = 0.3;                                  // seconds from neutral to the apex; > 0
  double hold = 0.5;                                   // seconds at the apex, at least; >= 0
  double offset = 0.5;                                 // seconds back to neutral; > 0
  std::vector<std::pair<BlendShape, float>> channels;  // apex weights in (0, 1]
};

struct ExpressionGroup {
  std::string name;
  bool intention = false;                // one of the 7 intention tags (else conversational)
  std::vector<std::size_t> expressions;  // indices into ExpressionLibrary::expressions
};

struct ExpressionLibrary {
  std::string source;  // file it came from, for messages
  std::vector<Expression> expressions;
  std::vector<ExpressionGroup> groups;

  const ExpressionGroup* find_group(std::string_view name) const;
  const Expression* find(std::string_view name) const;
};

// Parses the library's JSON text; `source` names it in errors. Throws orate::Error naming the
// source and the entry for malformed JSON, a wrong format tag or version, an unknown or repeated
// channel, a weight outside (0, 1], a non-positive onset or offset, a negative hold, a repeated
// name, an expression of an undeclared group, and an intention tag without a group or with an
// empty one.
ExpressionLibrary parse_expression_library(std::string_view json, const std::string& source);
ExpressionLibrary load_expression_library(const std::filesystem::path& path);

// The library shipped in assets/expressions.json, embedded at build time (parsed once).
const ExpressionLibrary& default_expression_library();

struct ExpressionOptions {
  std::uint64_t seed = 0;
  double intensity_variation = 0.1;  // non-forced intensities vary by up to this share; [0, 0.5]
  double lead_seconds = 0.15;        // the onset starts this much before the cue's span; [0, 1]
  double apex_share = 0.4;           // the apex falls at most this share into the span; (0, 1)
  // Conversational cues (when the library has the group): a question raise on the end of each
  // question, agreement on "yes" words, thinking in pauses of at least thinking_pause_seconds.
  bool conversational = true;
  double conversational_intensity = 0.5;  // [0, 1]
  double thinking_pause_seconds = 0.4;    // [0.1, 10]
};

struct PlacedExpression {
  std::size_t expression = 0;              // index into the library
  std::string name, group;                 // the expression's
  Seconds cue_start = 0.0, cue_end = 0.0;  // the span it shows
  double intensity = 0.0;                  // scales the authored weights; [0, 1]
  Seconds start = 0.0;                     // onset begins
  Seconds apex = 0.0;                      // apex reached
  Seconds release = 0.0;                   // hold ends, offset begins
  Seconds end = 0.0;                       // back to neutral
  bool forced = false;
  bool conversational = false;

  // The share of the apex pose at time t: 0 before start, smooth rise to 1 at apex, 1 until
  // release, smooth fall to 0 at end.
  double envelope(Seconds t) const;
};

// Throws orate::Error for options out of range or a cue whose group the library lacks.
std::vector<PlacedExpression> place_expressions(const ExpressionLibrary& library,
                                                const FaceCues& cues,
                                                const ExpressionOptions& options = {});

// The placed expressions summed on the grid of `grid` (its fps, start_time, frame_count), each
// weight clamped to [0, 1]; no rotations.
FaceTrack render_expressions(const ExpressionLibrary& library,
                             const std::vector<PlacedExpression>& placed, const FaceTrack& grid);

}  // namespace orate::face
