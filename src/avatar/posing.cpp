// An avatar posed for one frame; see posing.hpp.
#include "orate/avatar/posing.hpp"

#include <algorithm>
#include <array>
#include <cstdint>

#include "orate/core/error.hpp"

namespace orate::avatar {
namespace {

std::size_t u(int i) { return static_cast<std::size_t>(i); }

}  // namespace

std::vector<Eigen::Affine3f> world_transforms(const std::vector<Node>& nodes) {
  std::vector<Eigen::Affine3f> world(nodes.size(), Eigen::Affine3f::Identity());
  std::vector<char> done(nodes.size(), 0);
  // The loader refuses cycles, so walking up to a finished ancestor always ends.
  std::vector<int> chain;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    chain.clear();
    for (int at = static_cast<int>(i); at >= 0 && !done[u(at)]; at = nodes[u(at)].parent)
      chain.push_back(at);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const auto node = u(*it);
      const int parent = nodes[node].parent;
      world[node] = parent >= 0 ? world[u(parent)] * nodes[node].local_transform()
                                : nodes[node].local_transform();
      done[node] = 1;
    }
  }
  return world;
}

AvatarFrame rest_frame(const Avatar& avatar) {
  AvatarFrame frame;
  frame.nodes = avatar.nodes;
  frame.world = world_transforms(frame.nodes);
  frame.weights.reserve(avatar.meshes.size());
  for (const Mesh& mesh : avatar.meshes) {
    std::vector<float> weights(mesh.target_names.size(), 0.0f);
    for (std::size_t t = 0; t < weights.size() && t < mesh.default_weights.size(); ++t)
      weights[t] = mesh.default_weights[t];
    frame.weights.push_back(std::move(weights));
  }
  return frame;
}

AvatarFrame frame_of(const Avatar& avatar, const AvatarAnimation& animation, int frame) {
  AvatarFrame out = rest_frame(avatar);
  const int f = std::clamp(frame, 0, std::max(0, animation.frames - 1));
  const int count = static_cast<int>(avatar.nodes.size());
  for (const NodeTrack& track : animation.nodes) {
    if (track.node < 0 || track.node >= count)
      fail("{}: an animation track names node {}, the avatar has {}", avatar.source, track.node, count);
    Node& node = out.nodes[u(track.node)];
    if (u(f) < track.rotations.size()) node.rotation = track.rotations[u(f)].normalized();
    if (u(f) < track.translations.size()) node.translation = track.translations[u(f)];
  }
  out.world = world_transforms(out.nodes);
  for (const WeightTrack& track : animation.weights) {
    if (track.node < 0 || track.node >= count)
      fail("{}: a weight track names node {}, the avatar has {}", avatar.source, track.node, count);
    for (std::size_t m = 0; m < avatar.meshes.size(); ++m) {
      if (avatar.meshes[m].node != track.node) continue;
      std::vector<float>& weights = out.weights[m];
      const std::size_t at = u(f) * u(track.targets);
      for (std::size_t t = 0; t < weights.size() && t < u(track.targets) && at + t < track.weights.size(); ++t)
        weights[t] = track.weights[at + t];
    }
  }
  return out;
}

void pose_meshes(const Avatar& avatar, const AvatarFrame& frame, std::vector<PosedMesh>& out) {
  out.resize(avatar.meshes.size());
  std::vector<Mat4> joints;
  for (std::size_t m = 0; m < avatar.meshes.size(); ++m) {
    const Mesh& mesh = avatar.meshes[m];
    joints.clear();
    if (mesh.skin >= 0) {
      const Skin& skin = avatar.skins[u(mesh.skin)];
      for (std::size_t j = 0; j < skin.joints.size(); ++j)
        joints.push_back(frame.world[u(skin.joints[j])].matrix() * skin.inverse_bind_matrices[j]);
    }
    const Mat4 node_matrix = frame.world[u(mesh.node)].matrix();
    const std::vector<float>& weights = frame.weights[m];
    PosedMesh& posed = out[m];
    posed.primitives.resize(mesh.primitives.size());
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      const Primitive& primitive = mesh.primitives[p];
      PosedPrimitive& result = posed.primitives[p];
      const std::size_t n = primitive.positions.size();
      const bool has_normals = primitive.normals.size() == n;
      result.positions.assign(primitive.positions.begin(), primitive.positions.end());
      if (has_normals) result.normals.assign(primitive.normals.begin(), primitive.normals.end());
      else result.normals.clear();
      // Morph targets.
      for (std::size_t t = 0; t < primitive.targets.size() && t < weights.size(); ++t) {
        const float w = weights[t];
        if (w == 0.0f) continue;
        const MorphTarget& target = primitive.targets[t];
        for (std::size_t v = 0; v < n && v < target.position_deltas.size(); ++v)
          result.positions[v] += w * target.position_deltas[v];
        if (has_normals)
          for (std::size_t v = 0; v < n && v < target.normal_deltas.size(); ++v)
            result.normals[v] += w * target.normal_deltas[v];
      }
      // Skinning, or the node's transform.
      const bool skinned = !joints.empty() && primitive.joints.size() == n && primitive.weights.size() == n;
      for (std::size_t v = 0; v < n; ++v) {
        Mat4 blend;
        if (skinned) {
          blend.setZero();
          for (int k = 0; k < 4; ++k) {
            const float w = primitive.weights[v][k];
            const std::size_t joint = primitive.joints[v][static_cast<std::size_t>(k)];
            if (w != 0.0f && joint < joints.size()) blend += w * joints[joint];
          }
        } else {
          blend = node_matrix;
        }
        result.positions[v] = (blend * result.positions[v].homogeneous()).head<3>();
        if (has_normals) {
          const Vec3 normal = blend.topLeftCorner<3, 3>() * result.normals[v];
          const float length = normal.norm();
          result.normals[v] = length > 0.0f ? Vec3(normal / length) : Vec3::UnitY();
        }
      }
    }
  }
}

SkinStretch arm_skin_stretch(const Avatar& avatar, const std::vector<PosedMesh>& rest,
                             const std::vector<PosedMesh>& posed) {
  // Nodes of the forearms and wrists: the lower arms, the hands, and nodes under a lower arm
  // that are not under its hand (twist joints); fingers are the hands' humanoid descendants.
  enum class Part : std::uint8_t { other, arm, finger };
  std::vector<Part> part(avatar.nodes.size(), Part::other);
  for (const motion::Bone bone : motion::all_bones())
    if (const auto node = avatar.humanoid.find(bone); node && motion::is_finger(bone))
      part[u(*node)] = Part::finger;
  for (const auto& [lower, hand] : {std::pair{motion::Bone::left_lower_arm, motion::Bone::left_hand},
                                    std::pair{motion::Bone::right_lower_arm, motion::Bone::right_hand}}) {
    const auto l = avatar.humanoid.find(lower), h = avatar.humanoid.find(hand);
    if (!l) continue;
    part[u(*l)] = Part::arm;
    if (h) part[u(*h)] = Part::arm;
    std::vector<int> stack(avatar.nodes[u(*l)].children);
    while (!stack.empty()) {
      const int n = stack.back();
      stack.pop_back();
      if (h && n == *h) continue;
      if (part[u(n)] == Part::other) part[u(n)] = Part::arm;
      for (const int c : avatar.nodes[u(n)].children) stack.push_back(c);
    }
  }
  SkinStretch out;
  for (std::size_t m = 0; m < avatar.meshes.size() && m < rest.size() && m < posed.size(); ++m) {
    const Mesh& mesh = avatar.meshes[m];
    if (mesh.skin < 0) continue;
    const std::vector<int>& joints = avatar.skins[u(mesh.skin)].joints;
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      const Primitive& primitive = mesh.primitives[p];
      const std::size_t n = primitive.positions.size();
      if (primitive.joints.size() != n || primitive.weights.size() != n) continue;
      // Per vertex: bound to the arm, or mostly to a finger.
      std::vector<std::uint8_t> arm(n, 0), finger(n, 0);
      for (std::size_t v = 0; v < n; ++v) {
        float on_finger = 0.0f;
        for (std::size_t k = 0; k < 4; ++k) {
          const std::size_t joint = primitive.joints[v][k];
          if (joint >= joints.size()) continue;
          const Part of = part[u(joints[joint])];
          if (of == Part::arm && primitive.weights[v][static_cast<int>(k)] >= 0.1f) arm[v] = 1;
          if (of == Part::finger) on_finger += primitive.weights[v][static_cast<int>(k)];
        }
        finger[v] = on_finger >= 0.5f ? 1 : 0;
      }
      const std::vector<Vec3>& at_rest = rest[m].primitives[p].positions;
      const std::vector<Vec3>& now = posed[m].primitives[p].positions;
      for (std::size_t t = 0; t + 2 < primitive.indices.size(); t += 3) {
        const std::array<std::uint32_t, 3> v{primitive.indices[t], primitive.indices[t + 1],
                                             primitive.indices[t + 2]};
        if (!(arm[v[0]] || arm[v[1]] || arm[v[2]]) || finger[v[0]] || finger[v[1]] || finger[v[2]])
          continue;
        for (int e = 0; e < 3; ++e) {
          const std::uint32_t a = v[u(e)], b = v[u((e + 1) % 3)];
          const float before = (at_rest[a] - at_rest[b]).norm();
          if (before < 1e-6f) continue;
          const float ratio = (now[a] - now[b]).norm() / before;
          if (ratio > out.ratio) out = {ratio, static_cast<int>(m), static_cast<int>(p), static_cast<int>(t / 3)};
        }
      }
    }
  }
  return out;
}

}  // namespace orate::avatar
