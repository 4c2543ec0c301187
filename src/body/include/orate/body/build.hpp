// Building a motion database offline from a folder of BVH files (orate motion-db build).
//
//   using namespace orate::body;
//   BuildOptions options;
//   options.annotations = "tests/data/motion-db/bandai.annotations.json";  // optional manifest
//   options.skeleton_source = "zeggs/067_Speech_2_x_1_0.bvh";              // default: first file
//   MotionDatabase db = build_motion_database("mocap/", options);
//   save_motion_database("gestures.omdb", db);
//
// Steps (docs/motion-db.md): read every *.bvh under the folder (sorted, recursively) with its
// annotation (a NAME.json sidecar or a manifest entry); retarget each take onto the database
// skeleton and resample it to the database frame rate; compute motion strength; keep each
// annotated semantic segment whole as a node and cut the rest at local minima of motion strength
// into nodes between min_node_seconds and max_node_seconds; compute transition costs between every
// node's end and every node's start; keep edges below sigma (plus the cheapest few per node); keep
// the largest strongly connected component.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "orate/body/motion_database.hpp"

namespace orate::body {

struct SegmentationOptions {
  // Shortest beat/idle node, seconds; [0.1, max_node_seconds]. Default 0.5.
  double min_node_seconds = 0.5;
  // Longest beat/idle node, seconds; [min_node_seconds, 30]. Default 2.5. A stretch with no local
  // minimum in [min, max] is cut at its weakest frame there.
  double max_node_seconds = 2.5;
  // A frame is a local minimum when its (smoothed) strength is the lowest within this many
  // seconds either side; [0, 1]. Default 0.1.
  double minimum_half_window_seconds = 0.1;
  // Moving-average width applied to motion strength before looking for minima, seconds; [0, 1].
  // Default 0.1 (3 frames at 30 fps).
  double smoothing_seconds = 0.1;
};

struct GraphOptions {
  // Frames compared on each side of a transition (positions and velocities); [1, 30]. Default 5
  // (0.17 s at 30 fps). Nodes shorter than the window use all their frames, padded.
  int window_frames = 5;
  // Seconds that turn a velocity difference into a position difference (cost adds
  // |dp|^2 + (velocity_weight * |dv|)^2, both in leg lengths); [0, 1]. Default 0.1.
  double velocity_weight = 0.1;
  // Explicit edge threshold sigma (cost units, > 0). Unset: the sigma_percentile-th percentile
  // of all candidate costs.
  std::optional<double> sigma;
  // Percentile of the cost distribution used as sigma when `sigma` is unset; (0, 100].
  // Default 10: about a tenth of all transitions qualify.
  double sigma_percentile = 10.0;
  // Per node, its this-many cheapest outgoing and incoming transitions are kept even above sigma,
  // so that small clusters of unusual motion stay reachable and leavable; [0, 100]. Default 2.
  int min_edges_per_node = 2;
  // What to do with nodes outside the largest strongly connected component. false (default):
  // drop them (reported in BuildReport). true: keep them, joining each other component to the
  // largest by its cheapest edge in each direction (counted in edges_above_sigma), so no motion
  // is lost at the price of a few rough transitions.
  bool connect_components = false;
};

struct BuildOptions {
  // File (path relative to the folder, or its name without extension) whose skeleton the database
  // uses. Default: the first file in sorted order.
  std::optional<std::string> skeleton_source;
  // A manifest of annotations keyed by file name (see annotation.hpp); entries win over sidecars.
  std::optional<std::filesystem::path> annotations;
  // A user bone map (motion::read_bone_map, `--bone-map`): used for every take whose skeleton
  // has all the joints it names (the others are mapped by the rig tables); it must fit one take
  // at least. Empty: the rig tables alone. `bone_map_source` names it in errors.
  std::vector<motion::BoneAssignment> bone_map;
  std::string bone_map_source = "the bone map";
  // Database frame rate; every take is resampled to it; (0, 240]. Default 30.
  double frame_rate = 30.0;
  SegmentationOptions segmentation;
  GraphOptions graph;
  // Called with a line of progress per file (optional).
  std::function<void(const std::string&)> progress;
};

// Node cut points for one stretch of motion strength: returns the boundaries [b0=0, b1, ..., bn =
// strength.size()] so that each piece is a node. A stretch shorter than min_node_seconds gives one
// piece; a remainder shorter than min is merged into the previous piece. Exposed for tests.
std::vector<int> cut_at_strength_minima(std::span<const double> strength, double frame_rate,
                                        const SegmentationOptions& options);

// Fills edges, edge_offsets and report from the nodes' start/end features, then removes every
// node outside the largest strongly connected component (renumbering nodes and edges).
void build_motion_graph(MotionDatabase& db, const GraphOptions& options);

// Throws orate::Error naming the folder or file: a missing folder, a folder with no *.bvh files,
// a malformed BVH (the reader's FILE:LINE message), a bad annotation, an unknown skeleton_source,
// a skeleton the bone map cannot map.
MotionDatabase build_motion_database(const std::filesystem::path& directory,
                                     const BuildOptions& options = {});

// Human-readable summary for `orate motion-db info` (several lines, ends with a newline).
std::string describe_motion_database(const MotionDatabase& db, std::string_view name);

}  // namespace orate::body
