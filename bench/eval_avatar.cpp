// The built-in avatar (issue 8): generation time and size, and how its skin holds up under every
// gesture of the built-in library: elbow and wrist volume, and hands passing into the torso.
// Prints Markdown.
//   build/bench/eval_avatar [--runs 3] [--seeds 2]
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "orate/avatar/animation_export.hpp"
#include "orate/avatar/default_avatar.hpp"
#include "orate/avatar/glb_writer.hpp"
#include "orate/avatar/posing.hpp"
#include "orate/body/gesture_realiser.hpp"
#include "orate/motion/default_skeleton.hpp"
#include "orate/motion/retarget.hpp"

using namespace orate;
using avatar::Vec3;

namespace {

std::size_t u(int i) { return static_cast<std::size_t>(i); }

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The Body mesh's vertices round a joint in the rest pose (within 6 cm of it, and 1.5 cm of its
// plane across the limb), whose mean distance from the joint measures the limb's volume there.
struct Ring {
  std::string joint_name;
  int node = -1;
  std::vector<std::pair<std::size_t, std::size_t>> vertices;  // primitive, vertex
  double rest = 0.0;
  double worst = 1e9;
  std::vector<double> ratios;
};

// The torso as a star-shaped solid round the vertical axis through the hips: its surface's
// distance from the axis per 1 cm of height and 10 degrees of direction, from the shirt's
// vertices that only the hips and spine carry.
struct Torso {
  float bottom = 0.0f, top = 0.0f;
  static constexpr int kAngles = 36;
  std::vector<std::array<float, kAngles>> radius;
  float axis_x = 0.0f, axis_z = 0.0f;

  int row(float y) const { return static_cast<int>(std::floor((y - bottom) / 0.01f)); }
  static int column(float x, float z) {
    const float a = std::atan2(z, x) + std::numbers::pi_v<float>;
    return std::min(kAngles - 1, static_cast<int>(a / (2 * std::numbers::pi_v<float>) * kAngles));
  }
  // How far inside the torso a rest-space point is (negative: outside).
  float depth(const Vec3& p) const {
    const int r = row(p.y());
    if (r < 0 || r >= static_cast<int>(radius.size())) return -1.0f;
    const float x = p.x() - axis_x, z = p.z() - axis_z;
    const float bound = radius[u(r)][u(column(x, z))];
    return bound > 0.0f ? bound - std::hypot(x, z) : -1.0f;
  }
};

}  // namespace

int main(int argc, char** argv) {
  int runs = 3, seeds = 2;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--runs")) runs = std::max(1, std::atoi(argv[i + 1]));
    if (!std::strcmp(argv[i], "--seeds")) seeds = std::max(1, std::atoi(argv[i + 1]));
  }

  // Generation.
  std::vector<double> times;
  avatar::Avatar built;
  for (int r = 0; r < runs; ++r) {
    const auto start = std::chrono::steady_clock::now();
    built = avatar::generate_default_avatar();
    times.push_back(seconds_since(start));
  }
  std::sort(times.begin(), times.end());
  const auto write_start = std::chrono::steady_clock::now();
  const std::size_t glb_bytes = avatar::avatar_glb_bytes(built).size();
  const double write_seconds = seconds_since(write_start);
  std::printf("## Built-in avatar\n\n");
  std::printf("Generation: median %.2f s of %d runs (%.2f-%.2f), GLB encoding %.2f s, %.2f MB; "
              "%zu vertices, %zu triangles\n\n",
              times[times.size() / 2], runs, times.front(), times.back(), write_seconds,
              static_cast<double>(glb_bytes) / 1e6, built.vertex_count(), built.triangle_count());
  std::printf("| mesh | primitive | material | vertices | triangles | morph targets |\n|---|---|---|---|---|---|\n");
  for (const auto& mesh : built.meshes)
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p)
      std::printf("| %s | %zu | %s | %zu | %zu | %zu |\n", mesh.name.c_str(), p,
                  built.materials[u(mesh.primitives[p].material)].name.c_str(),
                  mesh.primitives[p].vertex_count(), mesh.primitives[p].triangle_count(),
                  mesh.target_names.size());

  // Rings at the elbows and wrists, and the torso, from the rest pose.
  const auto rest_world = built.rest_world_transforms();
  std::size_t body = 0;
  while (built.meshes[body].name != "Body") ++body;
  const avatar::Mesh& mesh = built.meshes[body];
  const auto joint_of = [&](std::uint16_t j) { return built.skins[0].joints[j]; };
  std::vector<Ring> rings;
  for (const char* name : {"LeftForeArm", "RightForeArm", "LeftHand", "RightHand"}) {
    Ring ring;
    ring.joint_name = name;
    ring.node = *built.find_node(name);
    const Vec3 at = rest_world[u(ring.node)].translation();
    const int child = built.nodes[u(ring.node)].children.front();
    const Vec3 along = ring.joint_name.find("Hand") != std::string::npos
                           ? Vec3((at - rest_world[u(built.nodes[u(ring.node)].parent)].translation()).normalized())
                           : Vec3((rest_world[u(child)].translation() - at).normalized());
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p)
      for (std::size_t v = 0; v < mesh.primitives[p].vertex_count(); ++v) {
        const Vec3& r = mesh.primitives[p].positions[v];
        if ((r - at).norm() > 0.06f || std::abs((r - at).dot(along)) > 0.015f) continue;
        ring.vertices.emplace_back(p, v);
        ring.rest += (r - at).norm();
      }
    ring.rest /= static_cast<double>(ring.vertices.size());
    rings.push_back(std::move(ring));
  }
  const std::array<int, 4> trunk = {*built.find_node("Hips"), *built.find_node("Spine"),
                                    *built.find_node("Spine1"), *built.find_node("Spine2")};
  Torso torso;
  torso.axis_x = rest_world[u(trunk[0])].translation().x();
  torso.axis_z = rest_world[u(trunk[0])].translation().z();
  torso.bottom = rest_world[u(trunk[0])].translation().y() - 0.1f;
  torso.top = rest_world[u(trunk[3])].translation().y() + 0.08f;
  torso.radius.assign(u(torso.row(torso.top) + 1), {});
  const avatar::Primitive& clothing = mesh.primitives[0];
  for (std::size_t v = 0; v < clothing.vertex_count(); ++v) {
    float on_trunk = 0.0f;
    for (int k = 0; k < 4; ++k)
      if (std::find(trunk.begin(), trunk.end(), joint_of(clothing.joints[v][u(k)])) != trunk.end())
        on_trunk += clothing.weights[v][k];
    const Vec3& p = clothing.positions[v];
    const int r = torso.row(p.y());
    if (on_trunk < 0.95f || r < 0 || r >= static_cast<int>(torso.radius.size())) continue;
    float& bound = torso.radius[u(r)][u(Torso::column(p.x() - torso.axis_x, p.z() - torso.axis_z))];
    bound = std::max(bound, std::hypot(p.x() - torso.axis_x, p.z() - torso.axis_z));
  }
  // Hand sample points: every 8th vertex of the hands' primitive.
  std::vector<std::size_t> hand_points;
  for (std::size_t v = 0; v < mesh.primitives[1].vertex_count(); v += 8) hand_points.push_back(v);

  // Every gesture, realised on the default skeleton and retargeted onto the avatar.
  const body::GestureLibrary library =
      body::load_gesture_library(std::string(ORATE_SOURCE_DIR) + "/assets/gestures/library.json");
  const motion::Skeleton skeleton = motion::default_skeleton();
  const motion::BoneMap bones = motion::map_bones(skeleton);
  const body::GestureSpace space(skeleton, bones);
  const avatar::AvatarSkeleton rig = avatar::avatar_skeleton(built);
  motion::RetargetOptions retarget;
  retarget.target_reference = rig.rest;
  long frames = 0, frames_inside = 0;
  float deepest = 0.0f;
  std::string deepest_at;
  std::vector<avatar::PosedMesh> posed;
  std::map<std::string, int> inside_by_gesture;
  const auto start = std::chrono::steady_clock::now();
  for (const body::Gesture& gesture : library.gestures)
    for (int seed = 1; seed <= seeds; ++seed) {
      const body::RealisedGesture take =
          body::realise(space, library, gesture, {.seed = static_cast<std::uint64_t>(seed)});
      const motion::Clip on_avatar = motion::retarget(take.clip, bones, rig.skeleton, rig.bones, retarget);
      for (int f = 0; f < on_avatar.frame_count(); f += 2) {
        avatar::AvatarFrame frame = avatar::rest_frame(built);
        for (int j = 0; j < rig.skeleton.size(); ++j) {
          avatar::Node& node = frame.nodes[u(rig.node_of_joint[u(j)])];
          node.rotation = on_avatar.frames[u(f)].rotations[u(j)].cast<float>().normalized();
          if (j == rig.bones.require(motion::Bone::hips))
            node.translation = on_avatar.frames[u(f)].translations[u(j)].cast<float>();
        }
        frame.world = avatar::world_transforms(frame.nodes);
        avatar::pose_meshes(built, frame, posed);
        const auto& primitives = posed[body].primitives;
        ++frames;
        for (Ring& ring : rings) {
          const Vec3 at = frame.world[u(ring.node)].translation();
          double sum = 0.0;
          for (const auto& [p, v] : ring.vertices) sum += (primitives[p].positions[v] - at).norm();
          const double ratio = sum / static_cast<double>(ring.vertices.size()) / ring.rest;
          ring.ratios.push_back(ratio);
          ring.worst = std::min(ring.worst, ratio);
        }
        // Hand points into the rest space of the trunk joint nearest their height.
        float frame_deepest = 0.0f;
        for (const std::size_t v : hand_points) {
          const Vec3& p = primitives[1].positions[v];
          int best = trunk[0];
          for (const int j : trunk)
            if (std::abs(frame.world[u(j)].translation().y() - p.y()) <
                std::abs(frame.world[u(best)].translation().y() - p.y()))
              best = j;
          const Vec3 rest_p = rest_world[u(best)] * (frame.world[u(best)].inverse() * p);
          frame_deepest = std::max(frame_deepest, torso.depth(rest_p));
        }
        if (frame_deepest > 0.01f) {
          ++frames_inside;
          ++inside_by_gesture[gesture.name];
        }
        if (frame_deepest > deepest) {
          deepest = frame_deepest;
          deepest_at = gesture.name + " seed " + std::to_string(seed) + " frame " + std::to_string(f);
        }
      }
    }
  std::printf("\nGestures: %zu gestures x %d seeds, %ld frames (every 2nd at 30 fps), posed in %.1f s\n\n",
              library.gestures.size(), seeds, frames, seconds_since(start));
  std::printf("| joint | volume kept, worst frame | 1st percentile | median |\n|---|---|---|---|\n");
  for (Ring& ring : rings) {
    std::sort(ring.ratios.begin(), ring.ratios.end());
    std::printf("| %s | %.2f | %.2f | %.2f |\n", ring.joint_name.c_str(), ring.worst,
                ring.ratios[ring.ratios.size() / 100], ring.ratios[ring.ratios.size() / 2]);
  }
  std::printf("\nHands more than 1 cm inside the torso: %ld of %ld frames; deepest %.1f cm (%s)\n",
              frames_inside, frames, deepest * 100.0f, deepest_at.empty() ? "-" : deepest_at.c_str());
  std::vector<std::pair<int, std::string>> worst;
  for (const auto& [name, count] : inside_by_gesture) worst.emplace_back(count, name);
  std::sort(worst.rbegin(), worst.rend());
  if (!worst.empty()) {
    std::printf("\nMost frames inside:");
    for (std::size_t i = 0; i < std::min<std::size_t>(8, worst.size()); ++i)
      std::printf(" %s %d%s", worst[i].second.c_str(), worst[i].first, i + 1 < std::min<std::size_t>(8, worst.size()) ? "," : "\n");
  }
  return 0;
}
