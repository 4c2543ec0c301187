// Annotations of motion-capture takes for the motion database: semantic segments and style tags.
//
//   using namespace orate::body;
//   // A sidecar beside take.bvh (take.json), or one entry of a manifest (see docs/motion-db.md):
//   //   {"format": "orate-motion-annotation", "version": 1, "style": ["calm"],
//   //    "segments": [{"kind": "thanks", "start": 0.4, "end": 2.1, "stroke": 1.2}]}
//   std::optional<TakeAnnotation> note = read_sidecar("take.json");   // nullopt: not ours
//   AnnotationManifest all = read_annotation_manifest("bandai.annotations.json");
//   resolve_segments(*note, /*take_seconds=*/4.2, "take.json");       // checks the time ranges
//
// Kinds are the 24 semantic kinds of DESIGN.md (orate::text::SemanticKind, without `clip`).
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "orate/text/tags.hpp"

namespace orate::body {

inline constexpr std::string_view kAnnotationFormat = "orate-motion-annotation";
inline constexpr std::string_view kManifestFormat = "orate-motion-annotations";
inline constexpr int kAnnotationVersion = 1;

struct SemanticSegment {
  text::SemanticKind kind = text::SemanticKind::emphasis;
  // Seconds from the take's start; unset start = 0, unset end = the take's end.
  std::optional<double> start;
  std::optional<double> end;
  // The gesture's stroke (its most expressive instant), seconds from the take's start; unset:
  // the frame of peak motion strength inside the segment.
  std::optional<double> stroke;
};

struct TakeAnnotation {
  std::vector<std::string> style;  // free-form style tags ("happy", "old", "bandai")
  std::vector<SemanticSegment> segments;
};

// Annotations for many takes, keyed by the BVH file name without extension ("take_001").
struct AnnotationManifest {
  std::filesystem::path source;
  std::map<std::string, TakeAnnotation> takes;
};

// Parses one annotation object (a sidecar, or one manifest entry without the format fields).
// Throws orate::Error naming `source` and the field: an unknown kind, a negative or reversed
// time range, a field of the wrong type.
TakeAnnotation parse_annotation_json(std::string_view json_text, std::string_view source);

// Reads NAME.json beside a BVH file. Returns nullopt when the file does not exist or is JSON that
// is not an orate annotation (no "format" field: e.g. the Bandai dataset's own label files);
// throws orate::Error on malformed JSON, another format version, or a bad field.
std::optional<TakeAnnotation> read_sidecar(const std::filesystem::path& path);

// Reads a manifest ({"format": "orate-motion-annotations", "version": 1, "takes": {...}}).
AnnotationManifest read_annotation_manifest(const std::filesystem::path& path);

// A segment with its range resolved against the take, in seconds.
struct ResolvedSegment {
  text::SemanticKind kind;
  double start = 0.0;
  double end = 0.0;
  std::optional<double> stroke;
};

// Fills unset times, then checks that every segment lies inside [0, take_seconds] (one frame of
// slack at 1/frame_rate), that stroke lies inside its segment, and that segments do not overlap.
// Returns them sorted by start. Throws orate::Error naming `source`.
std::vector<ResolvedSegment> resolve_segments(const TakeAnnotation& annotation,
                                              double take_seconds, double frame_rate,
                                              std::string_view source);

}  // namespace orate::body
