#include "orate/body/build.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "orate/body/annotation.hpp"
#include "orate/core/numeric.hpp"
#include "orate/core/strings.hpp"
#include "orate/core/error.hpp"
#include "orate/core/log.hpp"
#include "orate/motion/analysis.hpp"
#include "orate/motion/bvh.hpp"
#include "orate/motion/clip.hpp"
#include "orate/motion/retarget.hpp"

namespace orate::body {
namespace {

namespace fs = std::filesystem;
using motion::Clip;

struct SourceFile {
  fs::path path;
  std::string relative;  // '/' separators
  std::string stem;
};

std::vector<SourceFile> find_bvh_files(const fs::path& directory) {
  std::error_code ec;
  if (!fs::exists(directory, ec)) fail("{}: no such directory", directory.string());
  if (!fs::is_directory(directory, ec)) fail("{}: not a directory", directory.string());
  std::vector<SourceFile> files;
  try {
    for (auto it = fs::recursive_directory_iterator(
             directory, fs::directory_options::follow_directory_symlink);
         it != fs::recursive_directory_iterator(); ++it) {
      if (!it->is_regular_file()) continue;
      std::string ext = ascii_lower(it->path().extension().string());
      if (ext != ".bvh") continue;
      files.push_back({it->path(), fs::relative(it->path(), directory).generic_string(),
                       it->path().stem().string()});
    }
  } catch (const fs::filesystem_error& error) {
    fail("{}: cannot list the directory ({})", directory.string(), error.code().message());
  }
  if (files.empty()) fail("{}: no .bvh files in the directory (searched recursively)", directory.string());
  std::sort(files.begin(), files.end(),
            [](const SourceFile& a, const SourceFile& b) { return a.relative < b.relative; });
  return files;
}

bool same_skeleton(const motion::Skeleton& a, const motion::Skeleton& b) {
  constexpr double kOffsetTolerance = 1e-6;  // file units
  if (a.size() != b.size()) return false;
  for (int j = 0; j < a.size(); ++j) {
    const motion::Joint& x = a.joint(j);
    const motion::Joint& y = b.joint(j);
    if (x.name != y.name || x.parent != y.parent || x.channels != y.channels ||
        (x.offset - y.offset).norm() > kOffsetTolerance)
      return false;
  }
  return true;
}

// Values of one node boundary: `window` frames starting at `first` (clamped into the node).
void append_boundary(std::vector<float>& out, const motion::JointTrajectories& positions,
                     const motion::JointTrajectories& velocities, int node_first, int node_end,
                     int first, const TransitionFeatureLayout& layout) {
  for (int f = 0; f < layout.window; ++f) {
    const int frame = std::clamp(first + f, node_first, node_end - 1);
    for (int k = 0; k < positions.joint_count(); ++k) {
      const motion::Vec3 p = positions.at(frame, k) / layout.position_scale;
      const motion::Vec3 v = velocities.at(frame, k) / layout.velocity_scale;
      for (int c = 0; c < 3; ++c) out.push_back(static_cast<float>(p[c]));
      for (int c = 0; c < 3; ++c) out.push_back(static_cast<float>(v[c]));
    }
  }
}

}  // namespace

MotionDatabase build_motion_database(const fs::path& directory, const BuildOptions& options) {
  if (!(options.frame_rate > 0.0 && options.frame_rate <= 240.0))
    fail("motion-db: frame rate {} is outside (0, 240]", options.frame_rate);
  if (options.graph.window_frames < 1 || options.graph.window_frames > 30)
    fail("motion-db: transition window of {} frames is outside [1, 30]", options.graph.window_frames);
  if (!(options.graph.velocity_weight >= 0.0 && options.graph.velocity_weight <= 1.0))
    fail("motion-db: velocity weight {} is outside [0, 1]", options.graph.velocity_weight);
  // Checks the segmentation options before any file is read.
  cut_at_strength_minima({}, options.frame_rate, options.segmentation);

  const std::vector<SourceFile> files = find_bvh_files(directory);
  std::optional<AnnotationManifest> manifest;
  if (options.annotations) manifest = read_annotation_manifest(*options.annotations);

  std::size_t skeleton_file = 0;
  if (options.skeleton_source) {
    const auto it = std::find_if(files.begin(), files.end(), [&](const SourceFile& f) {
      return f.relative == *options.skeleton_source || f.stem == *options.skeleton_source ||
             fs::path(*options.skeleton_source).filename() == f.path.filename();
    });
    if (it == files.end())
      fail("{}: no file '{}' to take the database skeleton from", directory.string(),
           *options.skeleton_source);
    skeleton_file = static_cast<std::size_t>(it - files.begin());
  }

  // The user's bone map where it fits the take's skeleton, the rig tables elsewhere.
  bool bone_map_used = false;
  const auto bones_of = [&](const motion::Skeleton& skeleton, const fs::path& path) {
    if (options.bone_map.empty()) return motion::map_bones(skeleton, path.string());
    if (!motion::bone_map_fits(skeleton, options.bone_map)) {
      try {
        return motion::map_bones(skeleton, path.string());
      } catch (const Error&) {
        // Neither fits: say what the user's map lacks rather than what the tables do.
        return motion::map_bones(skeleton, options.bone_map, path.string(), options.bone_map_source);
      }
    }
    bone_map_used = true;
    return motion::map_bones(skeleton, options.bone_map, path.string(), options.bone_map_source);
  };
  MotionDatabase db;
  db.frame_rate = options.frame_rate;
  const Clip reference = motion::read_bvh(files[skeleton_file].path);
  db.skeleton = reference.skeleton;
  db.bones = bones_of(db.skeleton, files[skeleton_file].path);
  const motion::HumanoidReference target = motion::prepare_humanoid(reference, db.bones);
  db.up = target.up;
  db.leg_length = target.leg_length;
  if (!(db.leg_length > 0.0)) fail("{}: the skeleton has legs of zero length", files[skeleton_file].relative);

  db.features.bones.assign(motion::salient_bones().begin(), motion::salient_bones().end());
  db.features.window = options.graph.window_frames;
  db.features.position_scale = static_cast<float>(db.leg_length);
  db.features.velocity_scale = options.graph.velocity_weight > 0.0
                                   ? static_cast<float>(db.leg_length / options.graph.velocity_weight)
                                   : std::numeric_limits<float>::max();
  std::vector<int> feature_joints;
  for (motion::Bone bone : db.features.bones) feature_joints.push_back(db.bones.require(bone));

  const motion::MotionStrengthOptions strength_options{
      .space = motion::TrajectorySpace::heading, .up = db.up, .per_leg_length = true};
  const motion::TrajectoryOptions trajectory_options{.space = motion::TrajectorySpace::heading,
                                                     .up = db.up};
  const int min_gap_frames =
      static_cast<int>(std::lround(options.segmentation.min_node_seconds * db.frame_rate));
  int foreign_sidecars = 0;
  std::map<std::string, std::string> manifest_used;  // stem -> file

  for (std::size_t f = 0; f < files.size(); ++f) {
    const SourceFile& file = files[f];
    if (options.progress) options.progress(fmt::format("[{}/{}] {}", f + 1, files.size(), file.relative));
    Clip source = f == skeleton_file ? reference : motion::read_bvh(file.path);
    const double source_rate = source.frame_rate;
    Clip clip;
    if (same_skeleton(source.skeleton, db.skeleton)) {
      clip = std::move(source);
    } else {
      const motion::BoneMap source_bones = bones_of(source.skeleton, file.path);
      const motion::Retargeter retargeter(motion::prepare_humanoid(source, source_bones), target);
      clip = retargeter.retarget(source);
    }
    if (std::abs(clip.frame_rate - db.frame_rate) > 1e-9) clip = motion::resample(clip, db.frame_rate);
    const int frame_count = clip.frame_count();

    // Annotation: a manifest entry wins over a sidecar.
    std::optional<TakeAnnotation> annotation;
    std::string annotation_source;
    if (manifest) {
      if (auto it = manifest->takes.find(file.stem); it != manifest->takes.end()) {
        if (auto [used, fresh] = manifest_used.emplace(file.stem, file.relative); !fresh)
          fail("{}: take '{}' matches two files ({} and {})", manifest->source.string(), file.stem,
               used->second, file.relative);
        annotation = it->second;
        annotation_source = fmt::format("{}: take '{}'", manifest->source.string(), file.stem);
      }
    }
    if (!annotation) {
      fs::path sidecar = file.path;
      sidecar.replace_extension(".json");
      annotation = read_sidecar(sidecar);
      annotation_source = sidecar.string();
      std::error_code ec;
      if (!annotation && fs::exists(sidecar, ec)) ++foreign_sidecars;
    }
    const std::vector<ResolvedSegment> segments =
        annotation ? resolve_segments(*annotation, clip.duration(), db.frame_rate, annotation_source)
                   : std::vector<ResolvedSegment>{};

    const std::vector<double> strength = motion::motion_strength(clip, db.bones, strength_options);
    const motion::JointTrajectories positions =
        motion::joint_positions(clip, feature_joints, trajectory_options, &db.bones);
    const motion::JointTrajectories velocities = motion::joint_velocities(positions);

    const int take_index = static_cast<int>(db.takes.size());
    MotionTake take;
    take.source = file.relative;
    if (annotation) take.style = annotation->style;
    take.source_frame_rate = source_rate;
    take.first_frame = static_cast<int>(db.frames.size());
    take.frame_count = frame_count;

    auto add_node = [&](int first, int end, std::optional<text::SemanticKind> kind,
                        std::optional<double> stroke_seconds) {
      MotionNode node;
      node.take = take_index;
      node.first_frame = first;
      node.end_frame = end;
      node.kind = kind;
      double sum = 0.0, peak = -1.0;
      int peak_frame = first;
      for (int i = first; i < end; ++i) {
        const double s = strength[static_cast<std::size_t>(i)];
        sum += s;
        if (s > peak) {
          peak = s;
          peak_frame = i;
        }
      }
      node.stroke_frame = stroke_seconds
                              ? std::clamp(static_cast<int>(std::lround(*stroke_seconds * db.frame_rate)),
                                           first, end - 1) - first
                              : peak_frame - first;
      node.mean_strength = static_cast<float>(sum / (end - first));
      node.peak_strength = static_cast<float>(peak);
      db.nodes.push_back(node);
      append_boundary(db.start_features, positions, velocities, first, end, first, db.features);
      append_boundary(db.end_features, positions, velocities, first, end, end - db.features.window,
                      db.features);
    };
    auto add_beats = [&](int first, int end) {
      if (end - first < min_gap_frames) return;  // too short to be a node of its own
      const std::span<const double> stretch(strength.data() + first, static_cast<std::size_t>(end - first));
      const std::vector<int> cuts = cut_at_strength_minima(stretch, db.frame_rate, options.segmentation);
      for (std::size_t k = 0; k + 1 < cuts.size(); ++k)
        add_node(first + cuts[k], first + cuts[k + 1], std::nullopt, std::nullopt);
    };

    int cursor = 0;
    for (const ResolvedSegment& segment : segments) {
      const int first = std::clamp(static_cast<int>(std::lround(segment.start * db.frame_rate)), 0,
                                   frame_count - 1);
      const int end = std::clamp(static_cast<int>(std::lround(segment.end * db.frame_rate)),
                                 first + 1, frame_count);
      add_beats(cursor, first);
      add_node(first, end, segment.kind, segment.stroke);
      cursor = end;
    }
    add_beats(cursor, frame_count);

    db.frames.insert(db.frames.end(), std::make_move_iterator(clip.frames.begin()),
                     std::make_move_iterator(clip.frames.end()));
    for (double s : strength) db.strength.push_back(static_cast<float>(s));
    db.takes.push_back(std::move(take));
  }
  if (foreign_sidecars > 0)
    log::info("{}: {} .json files beside the takes are not orate annotations (no \"format\" field); "
              "ignored",
              directory.string(), foreign_sidecars);
  if (manifest)
    for (const auto& [stem, unused] : manifest->takes)
      if (!manifest_used.contains(stem))
        log::debug("{}: take '{}' has no file in {}", manifest->source.string(), stem, directory.string());
  if (db.nodes.empty())
    fail("{}: no nodes: every take is shorter than the minimum node length ({} s)",
         directory.string(), options.segmentation.min_node_seconds);

  if (!options.bone_map.empty() && !bone_map_used)
    fail("{}: {} fits none of the takes (no take's skeleton has every joint it names)",
         directory.string(), options.bone_map_source);
  db.edge_offsets.assign(db.nodes.size() + 1, 0);
  db.report.min_node_seconds = options.segmentation.min_node_seconds;
  db.report.max_node_seconds = options.segmentation.max_node_seconds;
  build_motion_graph(db, options.graph);
  db.validate(directory.string());
  if (!lively(db))
    log::warn("{}: the takes are nearly still (the 90th-percentile node moves under {:g} leg "
              "lengths per second): a body animated from them will barely gesture",
              directory.string(), kLivelyNodeStrength);
  return db;
}

std::string describe_motion_database(const MotionDatabase& db, std::string_view name) {
  std::string out;
  auto line = [&](const std::string& s) { out += s + '\n'; };
  double take_seconds = 0.0;
  for (const MotionTake& t : db.takes) take_seconds += t.frame_count / db.frame_rate;
  line(fmt::format("motion database {} (format version {})", name, kMotionDatabaseVersion));
  const auto rig = db.bones.rig ? motion::rig_name(*db.bones.rig) : std::string_view("custom");
  line(fmt::format("skeleton: {} joints ({} bones mapped, {} names), {:g} fps, up ({:g}, {:g}, {:g}), "
                   "leg length {:.3g}",
                   db.skeleton.size(), db.bones.mapped_count(), rig, db.frame_rate, db.up.x(),
                   db.up.y(), db.up.z(), db.leg_length));
  line(fmt::format("takes: {} ({:.2f} min of motion, {} frames)", db.takes.size(),
                   take_seconds / 60.0, db.frames.size()));
  std::map<text::SemanticKind, int> kinds;
  int beats = 0;
  double shortest = 1e30, longest = 0.0;
  for (int n = 0; n < static_cast<int>(db.nodes.size()); ++n) {
    const MotionNode& node = db.nodes[static_cast<std::size_t>(n)];
    if (node.kind) kinds[*node.kind]++;
    else ++beats;
    shortest = std::min(shortest, db.node_seconds(n));
    longest = std::max(longest, db.node_seconds(n));
  }
  const double node_seconds = db.total_node_seconds();
  line(fmt::format("nodes: {} ({} semantic, {} beat/idle), {:.2f} min; length {:.2f} to {:.2f} s, "
                   "mean {:.2f} s",
                   db.nodes.size(), db.nodes.size() - static_cast<std::size_t>(beats), beats,
                   node_seconds / 60.0, db.nodes.empty() ? 0.0 : shortest, longest,
                   db.nodes.empty() ? 0.0 : node_seconds / static_cast<double>(db.nodes.size())));
  std::vector<double> strengths;
  for (const MotionNode& node : db.nodes) strengths.push_back(node.mean_strength);
  line(fmt::format("motion strength per node: median {:.2f}, 90th percentile {:.2f} leg lengths/s{}",
                   percentile(strengths, 50.0), percentile(strengths, 90.0),
                   lively(db) ? "" : " (nearly still: too little motion to gesture with speech)"));
  std::string kind_list;
  for (const auto& [kind, count] : kinds) kind_list += fmt::format(" {} {}", text::to_string(kind), count);
  line(fmt::format("kinds ({} of {}):{}", kinds.size(), text::kSemanticKindCount,
                   kind_list.empty() ? " none" : kind_list));
  const std::string sigma_from =
      db.report.sigma_percentile >= 0.0
          ? fmt::format("{:g}th percentile of {} transition costs", db.report.sigma_percentile,
                        db.report.costs_compared)
          : std::string("given");
  line(fmt::format("edges: {} (sigma {:.4f}, {}; {} kept above sigma so every node has a way in and "
                   "out), mean out-degree {:.1f}",
                   db.edges.size(), db.report.sigma, sigma_from, db.report.edges_above_sigma,
                   db.nodes.empty() ? 0.0
                                    : static_cast<double>(db.edges.size()) /
                                          static_cast<double>(db.nodes.size())));
  line(fmt::format("components: largest strongly connected component kept: {} of {} nodes; "
                   "dropped {} nodes ({:.1f} s of motion)",
                   db.nodes.size(), db.report.nodes_before_pruning, db.report.nodes_dropped,
                   db.report.seconds_dropped));
  std::map<std::string, int> styles;
  for (const MotionTake& t : db.takes)
    for (const std::string& s : t.style) styles[s]++;
  std::string style_list;
  for (const auto& [style, count] : styles) style_list += fmt::format(" {} {}", style, count);
  line(fmt::format("styles:{}", style_list.empty() ? " none" : style_list));
  return out;
}

}  // namespace orate::body
