#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "orate/body/build.hpp"
#include "orate/core/error.hpp"

namespace orate::body {
namespace {

// Strongly connected components (Tarjan, iterative); returns the component id of every node.
std::vector<int> strongly_connected_components(int node_count,
                                               const std::vector<std::vector<int>>& out) {
  std::vector<int> index(static_cast<std::size_t>(node_count), -1), low(index.size()),
      component(index.size(), -1);
  std::vector<bool> on_stack(index.size(), false);
  std::vector<int> stack;
  int next_index = 0, next_component = 0;
  struct Frame {
    int node;
    std::size_t child;
  };
  for (int root = 0; root < node_count; ++root) {
    if (index[static_cast<std::size_t>(root)] >= 0) continue;
    std::vector<Frame> call = {{root, 0}};
    while (!call.empty()) {
      Frame& frame = call.back();
      const auto v = static_cast<std::size_t>(frame.node);
      if (frame.child == 0 && index[v] < 0) {
        index[v] = low[v] = next_index++;
        stack.push_back(frame.node);
        on_stack[v] = true;
      }
      if (frame.child < out[v].size()) {
        const auto w = static_cast<std::size_t>(out[v][frame.child++]);
        if (index[w] < 0) {
          call.push_back({static_cast<int>(w), 0});
        } else if (on_stack[w]) {
          low[v] = std::min(low[v], index[w]);
        }
        continue;
      }
      if (low[v] == index[v]) {
        int w;
        do {
          w = stack.back();
          stack.pop_back();
          on_stack[static_cast<std::size_t>(w)] = false;
          component[static_cast<std::size_t>(w)] = next_component;
        } while (w != frame.node);
        ++next_component;
      }
      const int finished = frame.node;
      call.pop_back();
      if (!call.empty()) {
        const auto parent = static_cast<std::size_t>(call.back().node);
        low[parent] = std::min(low[parent], low[static_cast<std::size_t>(finished)]);
      }
    }
  }
  return component;
}

}  // namespace

void build_motion_graph(MotionDatabase& db, const GraphOptions& options) {
  if (options.sigma && !(*options.sigma > 0.0))
    fail("motion-db: sigma {} must be a positive cost", *options.sigma);
  if (!(options.sigma_percentile > 0.0 && options.sigma_percentile <= 100.0))
    fail("motion-db: sigma percentile {} is outside (0, 100]", options.sigma_percentile);
  if (options.min_edges_per_node < 0 || options.min_edges_per_node > 100)
    fail("motion-db: min edges per node {} is outside [0, 100]", options.min_edges_per_node);

  const int n = static_cast<int>(db.nodes.size());
  const auto width = static_cast<std::size_t>(db.features.floats_per_boundary());
  const double value_count =
      static_cast<double>(db.features.window) * static_cast<double>(db.features.bones.size()) * 2.0;
  auto consecutive = [&](int i, int j) {
    const MotionNode& a = db.nodes[static_cast<std::size_t>(i)];
    const MotionNode& b = db.nodes[static_cast<std::size_t>(j)];
    return a.take == b.take && a.end_frame == b.first_frame;
  };

  // Cost of playing j after i: RMS difference of i's end window and j's start window.
  std::vector<float> cost(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0.0f);
  std::vector<float> candidates;
  for (int i = 0; i < n; ++i) {
    const float* end = db.end_features.data() + static_cast<std::size_t>(i) * width;
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      float c = 0.0f;
      if (!consecutive(i, j)) {
        const float* start = db.start_features.data() + static_cast<std::size_t>(j) * width;
        double sum = 0.0;
        for (std::size_t k = 0; k < width; ++k) {
          const double d = static_cast<double>(end[k]) - static_cast<double>(start[k]);
          sum += d * d;
        }
        c = static_cast<float>(std::sqrt(sum / value_count));
        candidates.push_back(c);
      }
      cost[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)] = c;
    }
  }
  auto cost_at = [&](int i, int j) {
    return cost[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)];
  };

  BuildReport& report = db.report;
  report.costs_compared = static_cast<std::int64_t>(candidates.size());
  if (options.sigma) {
    report.sigma = *options.sigma;
    report.sigma_percentile = -1.0;
  } else if (!candidates.empty()) {
    const auto rank = static_cast<std::size_t>(std::clamp(
        std::ceil(options.sigma_percentile / 100.0 * static_cast<double>(candidates.size())) - 1.0,
        0.0, static_cast<double>(candidates.size() - 1)));
    std::nth_element(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(rank),
                     candidates.end());
    report.sigma = candidates[rank];
    report.sigma_percentile = options.sigma_percentile;
  } else {
    report.sigma = 0.0;
    report.sigma_percentile = options.sigma_percentile;
  }

  // keep[i][j]: below sigma, consecutive, or among the cheapest few of i's exits / j's entries.
  std::vector<char> keep(cost.size(), 0);
  std::vector<int> order(static_cast<std::size_t>(n));
  const auto k_min = static_cast<std::size_t>(options.min_edges_per_node);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i != j && (consecutive(i, j) || cost_at(i, j) <= report.sigma))
        keep[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)] = 1;
  int above = 0;
  auto force = [&](int i, int j) {
    char& k = keep[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)];
    if (!k) {
      k = 1;
      ++above;
    }
  };
  for (int i = 0; i < n && k_min > 0; ++i) {
    std::iota(order.begin(), order.end(), 0);
    std::erase(order, i);
    const std::size_t take = std::min(k_min, order.size());
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(take), order.end(),
                      [&](int a, int b) { return cost_at(i, a) < cost_at(i, b); });
    for (std::size_t k = 0; k < take; ++k) force(i, order[k]);
    order.resize(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    std::erase(order, i);
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(take), order.end(),
                      [&](int a, int b) { return cost_at(a, i) < cost_at(b, i); });
    for (std::size_t k = 0; k < take; ++k) force(order[k], i);
    order.resize(static_cast<std::size_t>(n));
  }
  report.edges_above_sigma = above;

  std::vector<std::vector<int>> out(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (keep[static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)])
        out[static_cast<std::size_t>(i)].push_back(j);

  // The largest strongly connected component (most nodes; ties: most seconds of motion).
  std::vector<int> component = strongly_connected_components(n, out);
  const int components = n == 0 ? 0 : *std::max_element(component.begin(), component.end()) + 1;
  std::vector<int> size(static_cast<std::size_t>(components), 0);
  std::vector<int> frames(static_cast<std::size_t>(components), 0);
  for (int i = 0; i < n; ++i) {
    size[static_cast<std::size_t>(component[static_cast<std::size_t>(i)])]++;
    frames[static_cast<std::size_t>(component[static_cast<std::size_t>(i)])] +=
        db.nodes[static_cast<std::size_t>(i)].frame_count();
  }
  int best = 0;
  for (int c = 1; c < components; ++c)
    if (std::pair(size[static_cast<std::size_t>(c)], frames[static_cast<std::size_t>(c)]) >
        std::pair(size[static_cast<std::size_t>(best)], frames[static_cast<std::size_t>(best)]))
      best = c;

  if (options.connect_components && components > 1) {
    // Join every other component to the largest: its cheapest exit into it and entry from it.
    for (int c = 0; c < components; ++c) {
      if (c == best) continue;
      std::pair<float, std::pair<int, int>> in{std::numeric_limits<float>::max(), {-1, -1}}, out_of = in;
      for (int i = 0; i < n; ++i) {
        if (component[static_cast<std::size_t>(i)] != c) continue;
        for (int j = 0; j < n; ++j) {
          if (component[static_cast<std::size_t>(j)] != best) continue;
          out_of = std::min(out_of, {cost_at(i, j), {i, j}});
          in = std::min(in, {cost_at(j, i), {j, i}});
        }
      }
      for (const auto& [c_ij, edge] : {out_of, in}) {
        out[static_cast<std::size_t>(edge.first)].push_back(edge.second);
        ++report.edges_above_sigma;
      }
    }
    for (auto& list : out) std::sort(list.begin(), list.end());
    std::fill(component.begin(), component.end(), best);
  }

  std::vector<int> new_index(static_cast<std::size_t>(n), -1);
  report.nodes_before_pruning = n;
  report.nodes_dropped = 0;
  report.seconds_dropped = 0.0;
  std::vector<MotionNode> nodes;
  std::vector<float> start_features, end_features;
  for (int i = 0; i < n; ++i) {
    const auto iu = static_cast<std::size_t>(i);
    if (component[iu] != best) {
      report.nodes_dropped++;
      report.seconds_dropped += db.nodes[iu].frame_count() / db.frame_rate;
      continue;
    }
    new_index[iu] = static_cast<int>(nodes.size());
    nodes.push_back(db.nodes[iu]);
    start_features.insert(start_features.end(), db.start_features.begin() + static_cast<std::ptrdiff_t>(iu * width),
                          db.start_features.begin() + static_cast<std::ptrdiff_t>((iu + 1) * width));
    end_features.insert(end_features.end(), db.end_features.begin() + static_cast<std::ptrdiff_t>(iu * width),
                        db.end_features.begin() + static_cast<std::ptrdiff_t>((iu + 1) * width));
  }
  db.edges.clear();
  db.edge_offsets.assign(nodes.size() + 1, 0);
  for (int i = 0; i < n; ++i) {
    const int from = new_index[static_cast<std::size_t>(i)];
    if (from < 0) continue;
    for (int j : out[static_cast<std::size_t>(i)]) {
      const int to = new_index[static_cast<std::size_t>(j)];
      if (to < 0) continue;
      db.edges.push_back({from, to, cost_at(i, j)});
      db.edge_offsets[static_cast<std::size_t>(from) + 1]++;
    }
  }
  for (std::size_t k = 1; k < db.edge_offsets.size(); ++k) db.edge_offsets[k] += db.edge_offsets[k - 1];
  db.nodes = std::move(nodes);
  db.start_features = std::move(start_features);
  db.end_features = std::move(end_features);
}

}  // namespace orate::body
