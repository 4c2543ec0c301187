// The motion database: the runtime asset the body stage searches (a motion graph over segments
// of motion capture), and its versioned binary file.
//
//   using namespace orate::body;
//   MotionDatabase db = load_motion_database("gestures.omdb");   // throws on another version
//   for (const MotionNode& node : db.nodes)
//     if (node.kind == orate::text::SemanticKind::thanks) use(node);
//   for (const MotionEdge& edge : db.out_edges(node_index)) next(edge.to, edge.cost);
//   orate::motion::Clip clip = node_clip(db, node_index);        // on db.skeleton
//   save_motion_database("copy.omdb", db);                        // atomic
//
// Every node is a frame range of one take, all takes retargeted onto one skeleton and resampled
// to one frame rate. Per node the asset keeps what retrieval and synthesis need: its kind (a
// semantic gesture or a beat/idle segment), its stroke frame, motion-strength statistics, and the
// per-frame motion-strength curve (MotionDatabase::strength) for rhythm matching; per edge the
// transition cost. The transition features use an explicit layout (TransitionFeatureLayout) with
// the scales that normalised them stored beside the values. File layout: docs/motion-db.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "orate/motion/bone_map.hpp"
#include "orate/motion/skeleton.hpp"
#include "orate/text/tags.hpp"

namespace orate::body {

inline constexpr char kMotionDatabaseMagic[8] = {'O', 'R', 'A', 'T', 'E', 'M', 'D', 'B'};
inline constexpr std::uint32_t kMotionDatabaseVersion = 1;

// One source file, after retargeting and resampling.
struct MotionTake {
  std::string source;              // path relative to the build directory, '/' separators
  std::vector<std::string> style;  // style tags from its annotation
  double source_frame_rate = 30.0;
  int first_frame = 0;  // index of its first frame in MotionDatabase::frames
  int frame_count = 0;
};

struct MotionNode {
  int take = 0;
  int first_frame = 0;  // take-local, inclusive, at the database frame rate
  int end_frame = 0;    // take-local, exclusive
  // The semantic gesture the node performs; nullopt for beat / idle motion cut from the takes.
  std::optional<text::SemanticKind> kind;
  int stroke_frame = 0;  // node-local: annotated stroke, or the frame of peak motion strength
  float mean_strength = 0.0f;  // leg lengths per second (see MotionDatabase::strength)
  float peak_strength = 0.0f;

  int frame_count() const { return end_frame - first_frame; }
};

struct MotionEdge {
  int from = 0;
  int to = 0;
  float cost = 0.0f;  // transition cost (see docs/motion-db.md); consecutive nodes of a take: 0
};

// Which values make up one node boundary's transition feature: for each of `window` frames, for
// each bone of `bones`, position then velocity (3 + 3 floats) in the heading frame, positions
// divided by `position_scale`, velocities by `velocity_scale`.
struct TransitionFeatureLayout {
  std::vector<motion::Bone> bones;  // salient bones, in value order
  int window = 0;                   // frames per boundary
  float position_scale = 1.0f;      // database units (the leg length)
  float velocity_scale = 1.0f;      // database units per second (leg length / velocity weight)

  int floats_per_frame() const { return static_cast<int>(bones.size()) * 6; }
  int floats_per_boundary() const { return window * floats_per_frame(); }
  // Offset of bone k's position (velocity: + 3) inside frame f of a boundary block.
  int offset(int frame, int bone_index) const { return frame * floats_per_frame() + bone_index * 6; }
};

// How the database was built, and what the graph step removed.
struct BuildReport {
  double sigma = 0.0;               // edge threshold actually used
  double sigma_percentile = 0.0;    // percentile of the cost distribution it came from (or -1)
  std::int64_t costs_compared = 0;  // candidate transitions evaluated
  int edges_above_sigma = 0;        // kept only so a node stays reachable and leavable
  int nodes_before_pruning = 0;
  int nodes_dropped = 0;            // outside the largest strongly connected component
  double seconds_dropped = 0.0;
  double min_node_seconds = 0.0;
  double max_node_seconds = 0.0;
};

struct MotionDatabase {
  motion::Skeleton skeleton;
  motion::BoneMap bones;
  motion::Vec3 up = motion::Vec3::UnitY();
  double frame_rate = 30.0;
  double leg_length = 1.0;  // of `skeleton`, database units

  std::vector<MotionTake> takes;
  std::vector<motion::Pose> frames;  // every take's frames, take after take
  // Per frame (indexed like `frames`): motion strength, the sum of the salient joints' speeds in
  // the heading frame, in leg lengths per second.
  std::vector<float> strength;

  std::vector<MotionNode> nodes;
  std::vector<MotionEdge> edges;          // sorted by `from`, then `to`
  std::vector<int> edge_offsets;          // nodes.size() + 1: out-edges of n are
                                          // edges[edge_offsets[n], edge_offsets[n + 1])
  TransitionFeatureLayout features;
  std::vector<float> start_features;      // nodes.size() * features.floats_per_boundary()
  std::vector<float> end_features;        // same
  BuildReport report;

  std::span<const MotionEdge> out_edges(int node) const;
  // Global index in `frames` / `strength` of a node's first frame.
  int global_frame(int node) const;
  double node_seconds(int node) const;
  double total_node_seconds() const;
  std::span<const float> node_strength(int node) const;

  // Throws orate::Error naming `source` when indices, sizes or values are inconsistent.
  void validate(std::string_view source) const;
};

// The node's frames as a clip on the database skeleton.
motion::Clip node_clip(const MotionDatabase& db, int node);

// Versioned binary asset (magic "ORATEMDB", format kMotionDatabaseVersion, little-endian, float32
// values); written atomically.
void save_motion_database(const std::filesystem::path& path, const MotionDatabase& db);

// Throws orate::Error with one line naming the file: not a motion database, another format
// version ("... format version 2, this orate reads version 1: rebuild it with orate motion-db
// build"), truncated, or inconsistent contents.
MotionDatabase load_motion_database(const std::filesystem::path& path);

// Whether the database moves enough to gesture with speech: the 90th percentile of its nodes'
// mean motion strength reaches kLivelyNodeStrength (leg lengths per second). Measured (motion-db
// info): the built-in gestures 2.14, ZEGGS + Bandai 6.15, the Bandai takes alone 5.20, the
// built-in library's idle takes alone 0.48.
inline constexpr double kLivelyNodeStrength = 1.0;
bool lively(const MotionDatabase& db);

}  // namespace orate::body
