#include "orate/body/motion_database.hpp"

#include <cmath>

#include "orate/core/error.hpp"
#include "orate/core/numeric.hpp"

namespace orate::body {

std::span<const MotionEdge> MotionDatabase::out_edges(int node) const {
  const auto n = static_cast<std::size_t>(node);
  const auto first = static_cast<std::size_t>(edge_offsets.at(n));
  const auto last = static_cast<std::size_t>(edge_offsets.at(n + 1));
  return std::span<const MotionEdge>(edges).subspan(first, last - first);
}

int MotionDatabase::global_frame(int node) const {
  const MotionNode& n = nodes.at(static_cast<std::size_t>(node));
  return takes.at(static_cast<std::size_t>(n.take)).first_frame + n.first_frame;
}

double MotionDatabase::node_seconds(int node) const {
  return nodes.at(static_cast<std::size_t>(node)).frame_count() / frame_rate;
}

double MotionDatabase::total_node_seconds() const {
  double total = 0.0;
  for (const MotionNode& n : nodes) total += n.frame_count();
  return total / frame_rate;
}

std::span<const float> MotionDatabase::node_strength(int node) const {
  return std::span<const float>(strength).subspan(
      static_cast<std::size_t>(global_frame(node)),
      static_cast<std::size_t>(nodes.at(static_cast<std::size_t>(node)).frame_count()));
}

void MotionDatabase::validate(std::string_view source) const {
  if (skeleton.empty()) fail("{}: the database has no skeleton", source);
  if (!(frame_rate > 0.0) || !std::isfinite(frame_rate))
    fail("{}: frame rate {} is not a positive number", source, frame_rate);
  if (strength.size() != frames.size())
    fail("{}: {} motion-strength values for {} frames", source, strength.size(), frames.size());
  std::size_t expected_first = 0;
  for (std::size_t t = 0; t < takes.size(); ++t) {
    const MotionTake& take = takes[t];
    if (take.first_frame != static_cast<int>(expected_first) || take.frame_count <= 0)
      fail("{}: take {} ('{}') has frames [{}, +{}), expected to start at {}", source, t,
           take.source, take.first_frame, take.frame_count, expected_first);
    expected_first += static_cast<std::size_t>(take.frame_count);
  }
  if (expected_first != frames.size())
    fail("{}: takes cover {} frames, the database has {}", source, expected_first, frames.size());
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    const MotionNode& node = nodes[n];
    if (node.take < 0 || node.take >= static_cast<int>(takes.size()))
      fail("{}: node {} refers to take {} of {}", source, n, node.take, takes.size());
    const int take_frames = takes[static_cast<std::size_t>(node.take)].frame_count;
    if (node.first_frame < 0 || node.end_frame > take_frames || node.end_frame <= node.first_frame)
      fail("{}: node {} has frames [{}, {}) outside its take's {} frames", source, n,
           node.first_frame, node.end_frame, take_frames);
    if (node.stroke_frame < 0 || node.stroke_frame >= node.frame_count())
      fail("{}: node {} has its stroke at frame {} of {}", source, n, node.stroke_frame,
           node.frame_count());
  }
  if (edge_offsets.size() != nodes.size() + 1 || edge_offsets.front() != 0 ||
      edge_offsets.back() != static_cast<int>(edges.size()))
    fail("{}: edge index does not match {} nodes and {} edges", source, nodes.size(), edges.size());
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    if (edge_offsets[n + 1] < edge_offsets[n]) fail("{}: edge index is not sorted", source);
    for (int e = edge_offsets[n]; e < edge_offsets[n + 1]; ++e) {
      const MotionEdge& edge = edges[static_cast<std::size_t>(e)];
      if (edge.from != static_cast<int>(n) || edge.to < 0 ||
          edge.to >= static_cast<int>(nodes.size()) || !std::isfinite(edge.cost))
        fail("{}: edge {} ({} -> {}) is inconsistent with {} nodes", source, e, edge.from, edge.to,
             nodes.size());
    }
  }
  const auto boundary = static_cast<std::size_t>(features.floats_per_boundary());
  if (start_features.size() != nodes.size() * boundary ||
      end_features.size() != nodes.size() * boundary)
    fail("{}: transition features hold {} and {} values, expected {} per node boundary", source,
         start_features.size(), end_features.size(), boundary);
}

motion::Clip node_clip(const MotionDatabase& db, int node) {
  motion::Clip clip;
  clip.skeleton = db.skeleton;
  clip.frame_rate = db.frame_rate;
  const auto first = static_cast<std::ptrdiff_t>(db.global_frame(node));
  const auto count = static_cast<std::ptrdiff_t>(db.nodes.at(static_cast<std::size_t>(node)).frame_count());
  clip.frames.assign(db.frames.begin() + first, db.frames.begin() + first + count);
  return clip;
}

bool lively(const MotionDatabase& db) {
  std::vector<double> strengths;
  for (const MotionNode& node : db.nodes) strengths.push_back(node.mean_strength);
  return !strengths.empty() && percentile(strengths, 90.0) >= kLivelyNodeStrength;
}

}  // namespace orate::body
