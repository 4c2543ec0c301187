// The generated avatar's body: clothing (shirt, trousers, shoes) and hands, sculpted on the
// default skeleton's T-pose, with skin weights from the primitives each vertex lies near.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "generator.hpp"
#include "orate/core/error.hpp"

namespace orate::avatar::generator {
namespace {

using Quat = Eigen::Quaternionf;

std::size_t u(int i) { return static_cast<std::size_t>(i); }

// The clothing's cells and triangle budgets (metres, triangles).
constexpr float kClothCell = 0.0065f;
constexpr float kShoeCell = 0.004f;
constexpr float kHandCell = 0.0012f;

void set_uvs(Part& part, const Vec2& uv) { part.uvs.assign(part.mesh.positions.size(), uv); }

Part sculpted(const Sculpt& sculpt, const Bindings& bindings, const Rig& rig, float cell,
              std::size_t triangles, float falloff, int smoothing) {
  Part part;
  part.mesh = mesh_surface(sculpt, cell, triangles);
  part.skin = skin_weights(sculpt, bindings, part.mesh, rig.skeleton.size(), falloff, smoothing);
  return part;
}

// Shirt: torso and sleeves to the wrists, the cuffs cut flat.
Part make_shirt(const Rig& rig, Bindings& bindings) {
  Sculpt shirt;
  const int hips = rig.joint("Hips"), spine = rig.joint("Spine"), spine1 = rig.joint("Spine1"),
            spine2 = rig.joint("Spine2"), neck = rig.joint("Neck");
  // The torso bends along the spine: weights by height between the spine joints.
  const int torso = bindings.custom([&rig, hips, spine, spine1, spine2, neck](
                                        const Vec3& p, Bindings::Weights& w, float scale) {
    const std::array<int, 5> chain{hips, spine, spine1, spine2, neck};
    const float y = p.y();
    for (std::size_t i = 0; i + 1 < chain.size(); ++i) {
      const float y0 = rig.world[u(chain[i])].y(), y1 = rig.world[u(chain[i + 1])].y();
      if (y < y1 || i + 2 == chain.size()) {
        const float t = smoothstep(y0, y1, y);
        w[u(chain[i])] += scale * (1.0f - t);
        w[u(chain[i + 1])] += scale * t;
        return;
      }
    }
  });
  const Vec3 pelvis = rig.at("Hips");
  shirt.add(ellipsoid(Vec3(0, 1.285f, -0.004f), Vec3(0.132f, 0.135f, 0.095f)), 0.0f, torso);
  shirt.add(ellipsoid(Vec3(0, 1.15f, 0.004f), Vec3(0.118f, 0.13f, 0.088f)), 0.06f, torso);
  shirt.add(ellipsoid(Vec3(0, pelvis.y() + 0.02f, 0.0f), Vec3(0.136f, 0.09f, 0.092f)), 0.06f, torso);
  for (const char* side : {"Left", "Right"}) {
    const std::string s = side;
    const int shoulder = rig.joint(s + "Shoulder"), arm = rig.joint(s + "Arm"),
              forearm = rig.joint(s + "ForeArm"), hand = rig.joint(s + "Hand");
    const Vec3 ps = rig.world[u(shoulder)], pa = rig.world[u(arm)], pf = rig.world[u(forearm)],
               ph = rig.world[u(hand)];
    const float x = ps.x() > 0 ? 1.0f : -1.0f;
    const Vec3 along = (ph - pf).normalized();
    // Trapezius: from the collar, thinning and sloping down to the shoulder joint, which the
    // sleeve's top rounds over.
    const int deltoid = bindings.blend(spine2, ps, arm, pa, 0.2f, 1.0f);
    shirt.add(round_cone(Vec3(x * 0.05f, 1.415f, -0.018f),
                         Vec3(pa.x() - x * 0.02f, pa.y() - 0.005f, pa.z() - 0.005f), 0.045f, 0.037f),
              0.03f, deltoid);
    shirt.add(round_cone(pa, pf, 0.046f, 0.04f), 0.03f, bindings.blend(arm, pa, forearm, pf,
                                                                       0.8f, 1.05f));
    const Vec3 cuff = ph - 0.03f * along;
    shirt.add(round_cone(pf, cuff + 0.02f * along, 0.041f, 0.035f), 0.02f,
              bindings.blend(forearm, pf, hand, ph, 1.0f, 1.2f));
    // The cuff: the sleeve ends flat 3 cm before the wrist joint.
    shirt.subtract(rounded_box(cuff + 0.1f * along, Vec3(0.1f, 0.1f, 0.1f), 0.0f, rig.turn(hand)),
                   0.003f);
  }
  Part part = sculpted(shirt, bindings, rig, kClothCell, 6000, 0.012f, 4);
  set_uvs(part, atlas::kShirt);
  return part;
}

// Trousers: pelvis and legs down to the shoes.
Part make_trousers(const Rig& rig, Bindings& bindings) {
  Sculpt trousers;
  const int hips = rig.joint("Hips");
  const Vec3 pelvis = rig.at("Hips");
  trousers.add(ellipsoid(pelvis + Vec3(0, -0.02f, -0.005f), Vec3(0.132f, 0.11f, 0.094f)), 0.0f,
               bindings.bone(hips));
  for (const char* side : {"Left", "Right"}) {
    const std::string s = side;
    const int up = rig.joint(s + "UpLeg"), leg = rig.joint(s + "Leg"), foot = rig.joint(s + "Foot");
    const Vec3 pu = rig.world[u(up)], pl = rig.world[u(leg)], pf = rig.world[u(foot)];
    trousers.add(round_cone(pu, pl, 0.074f, 0.05f), 0.035f,
                 bindings.blend(up, pu, leg, pl, 0.85f, 1.08f));
    trousers.add(round_cone(pl, pf + Vec3(0, 0.03f, 0), 0.05f, 0.043f), 0.03f,
                 bindings.blend(leg, pl, foot, pf, 0.9f, 1.1f));
  }
  // The hems: flat, just above the shoes' tops.
  trousers.subtract(rounded_box(Vec3(0, -0.1f + 0.105f, 0), Vec3(1, 0.1f, 1), 0.0f), 0.003f);
  Part part = sculpted(trousers, bindings, rig, kClothCell, 4500, 0.02f, 4);
  set_uvs(part, atlas::kTrousers);
  return part;
}

Part make_shoes(const Rig& rig, Bindings& bindings) {
  Part shoes;
  for (const char* side : {"Left", "Right"}) {
    const std::string s = side;
    const int foot = rig.joint(s + "Foot"), toes = rig.joint(s + "ToeBase");
    const Vec3 pf = rig.world[u(foot)], pt = rig.world[u(toes)];
    Sculpt shoe;
    const int binding = bindings.blend(foot, pf, toes, pt, 0.85f, 1.15f);
    // Sole to ankle: a rounded box from heel to toe, and the upper round the ankle.
    shoe.add(rounded_box(Vec3(pf.x(), 0.035f, 0.045f), Vec3(0.03f, 0.02f, 0.1f), 0.015f), 0.0f,
             binding);
    shoe.add(round_cone(Vec3(pf.x(), 0.05f, -0.02f), Vec3(pf.x(), 0.13f, -0.012f), 0.048f, 0.046f),
             0.04f, bindings.bone(foot));
    // Cut flat at the top (the trousers go into it) and at the sole, which stands at y = 0.
    shoe.subtract(rounded_box(Vec3(pf.x(), 0.2f, 0), Vec3(0.1f, 0.06f, 0.2f), 0.0f), 0.004f);
    shoe.subtract(rounded_box(Vec3(pf.x(), -0.1f, 0), Vec3(0.1f, 0.1f, 0.2f), 0.0f), 0.002f);
    Part part = sculpted(shoe, bindings, rig, kShoeCell, 800, 0.015f, 3);
    // The sole's rim in its own colour.
    part.uvs.resize(part.mesh.positions.size());
    for (std::size_t v = 0; v < part.uvs.size(); ++v)
      part.uvs[v] = part.mesh.positions[v].y() < 0.014f ? atlas::kSole : atlas::kShoes;
    if (shoes.mesh.positions.empty())
      shoes = std::move(part);
    else
      append(shoes, part);
  }
  return shoes;
}

// A hand: wrist (inside the sleeve), palm, thenar, thumb and four fingers of three phalanges.
Part make_hand(const Rig& rig, Bindings& bindings, const std::string& side) {
  Sculpt hand;
  const int j_hand = rig.joint(side + "Hand"), j_forearm = rig.joint(side + "ForeArm");
  const Vec3 ph = rig.world[u(j_hand)], pf = rig.world[u(j_forearm)];
  const float x = ph.x() > 0 ? 1.0f : -1.0f;
  // A point of the hand, given for the left hand in the T-pose's axes (fingers along +x).
  const auto at = [&](const Vec3& v) { return rig.point(j_hand, Vec3(v.x() * x, v.y(), v.z())); };
  const Quat turn = rig.turn(j_hand);
  // Fingers first, each a chain of hard-united capsules (no webbing between them), then the palm
  // blended onto their bases.
  struct Finger {
    const char* name;
    float radius;
  };
  for (const Finger finger : {Finger{"Index", 0.0088f}, Finger{"Middle", 0.009f},
                              Finger{"Ring", 0.0085f}, Finger{"Pinky", 0.0076f}}) {
    for (int b = 1; b <= 3; ++b) {
      const int joint = rig.joint(side + "Hand" + finger.name + std::to_string(b));
      const Vec3 a = rig.world[u(joint)];
      const std::vector<int> children = rig.skeleton.children(joint);
      const Vec3 end = children.empty()
                           ? rig.point(joint, rig.skeleton.joint(joint)
                                                  .end_site.value_or(motion::Vec3::Zero())
                                                  .cast<float>())
                           : rig.world[u(children.front())];
      const float r0 = finger.radius * (1.0f - 0.09f * static_cast<float>(b - 1));
      const float r1 = r0 * (b == 3 ? 0.82f : 0.93f);
      // The tip stops short of the end site by its radius.
      const Vec3 tip = b == 3 ? Vec3(end - (end - a).normalized() * r1) : end;
      const int binding = children.empty() ? bindings.bone(joint)
                                           : bindings.blend(joint, a, children.front(), end,
                                                            0.88f, 1.05f);
      hand.add(round_cone(a, tip, r0, r1), 0.0f, binding);
    }
  }
  // Thumb: metacarpal from inside the palm's heel, then two phalanges.
  const int t1 = rig.joint(side + "HandThumb1"), t2 = rig.joint(side + "HandThumb2"),
            t3 = rig.joint(side + "HandThumb3");
  const Vec3 p1 = rig.world[u(t1)], p2 = rig.world[u(t2)], p3 = rig.world[u(t3)];
  const Vec3 thumb_tip =
      rig.point(t3, rig.skeleton.joint(t3).end_site.value_or(motion::Vec3::Zero()).cast<float>() * 0.8f);
  hand.add(round_cone(p2, p3, 0.0096f, 0.009f), 0.0f, bindings.blend(t2, p2, t3, p3, 0.85f, 1.05f));
  hand.add(round_cone(p3, thumb_tip, 0.009f, 0.008f), 0.0f, bindings.bone(t3));
  hand.add(round_cone(p1, p2, 0.0125f, 0.0105f), 0.006f, bindings.blend(t1, p1, t2, p2, 0.8f, 1.05f));
  // Palm: a rounded slab from the wrist to the knuckles, a little thicker at the heel.
  const int palm = bindings.bone(j_hand);
  hand.add(rounded_box(at(Vec3(0.052f, 0.001f, -0.002f)), Vec3(0.036f, 0.005f, 0.03f), 0.011f,
                       turn),
           0.008f, palm);
  hand.add(ellipsoid(at(Vec3(0.03f, -0.007f, 0.02f)), Vec3(0.028f, 0.013f, 0.017f), turn),
           0.01f, bindings.blend(j_hand, ph, t1, p1, 0.6f, 1.2f));
  // The wrist, reaching into the sleeve; it turns with the hand, the sleeve with the forearm.
  hand.add(round_cone(at(Vec3(-0.07f, 0, 0)), at(Vec3(0.012f, 0, 0)), 0.026f,
                      0.025f),
           0.012f, bindings.blend(j_forearm, pf, j_hand, ph, 0.86f, 1.04f));
  Part part = sculpted(hand, bindings, rig, kHandCell, 3500, 0.006f, 3);
  set_uvs(part, kPlainSkin);
  return part;
}

}  // namespace

Rig::Rig(motion::Skeleton s) : skeleton(std::move(s)) {
  const std::size_t n = u(skeleton.size());
  rest.assign(n, Quat::Identity());
  rest[u(joint("LeftArm"))] = Quat(Eigen::AngleAxisf(-kArmDrop, Vec3::UnitZ()));
  rest[u(joint("RightArm"))] = Quat(Eigen::AngleAxisf(kArmDrop, Vec3::UnitZ()));
  frame.resize(n);
  world.resize(n);
  for (int j = 0; j < skeleton.size(); ++j) {
    const motion::Joint& joint = skeleton.joint(j);
    const Eigen::Affine3f local = Eigen::Translation3f(joint.offset.cast<float>()) * rest[u(j)];
    frame[u(j)] = joint.parent < 0 ? local : frame[u(joint.parent)] * local;
    world[u(j)] = frame[u(j)].translation();
  }
}

int Rig::joint(std::string_view name) const { return skeleton.index_of(name); }

int Bindings::bone(int joint) {
  return custom([joint](const Vec3&, Weights& w, float scale) { w[u(joint)] += scale; });
}

int Bindings::blend(int a, const Vec3& pa, int b, const Vec3& pb, float from, float to) {
  const Vec3 axis = pb - pa;
  const float length2 = axis.squaredNorm();
  return custom([=](const Vec3& p, Weights& w, float scale) {
    const float t = smoothstep(from, to, (p - pa).dot(axis) / length2);
    w[u(a)] += scale * (1.0f - t);
    w[u(b)] += scale * t;
  });
}

int Bindings::custom(std::function<void(const Vec3&, Weights&, float)> binding) {
  list_.push_back(std::move(binding));
  return static_cast<int>(list_.size()) - 1;
}

void Bindings::apply(int tag, const Vec3& p, Weights& weights, float scale) const {
  list_.at(u(tag))(p, weights, scale);
}

Skinning skin_weights(const Sculpt& sculpt, const Bindings& bindings, const RawMesh& mesh,
                      int joint_count, float falloff, int smoothing) {
  const std::size_t n = mesh.positions.size();
  const std::size_t joints = u(joint_count);
  std::vector<float> weights(n * joints, 0.0f);
  Bindings::Weights w(joints);
  for (std::size_t v = 0; v < n; ++v) {
    std::fill(w.begin(), w.end(), 0.0f);
    const Vec3& p = mesh.positions[v];
    std::vector<Sculpt::Near> near = sculpt.near(p, 6.0f * falloff);
    if (near.empty()) near = sculpt.near(p, 1.0f);
    if (near.empty()) fail("avatar generator: a vertex at ({}, {}, {}) is near no part", p.x(), p.y(), p.z());
    float nearest = near.front().distance;
    for (const auto& candidate : near) nearest = std::min(nearest, candidate.distance);
    for (const auto& candidate : near)
      bindings.apply(candidate.tag, p, w,
                     std::exp(-(std::max(candidate.distance, nearest) - nearest) / falloff));
    const float total = std::accumulate(w.begin(), w.end(), 0.0f);
    for (std::size_t j = 0; j < joints; ++j) weights[v * joints + j] = w[j] / total;
  }
  // Smooth over the mesh: each vertex moves half way to the mean of its neighbours within
  // 3 x falloff (a simplified flat stretch has long edges: across one, the hand's weight reached
  // the far end of the wrist inside the sleeve, 7 cm away, and stretched the skin there tenfold).
  std::vector<std::vector<std::uint32_t>> neighbours(n);
  const float reach = 3.0f * falloff;
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = mesh.indices[t + u(k)], b = mesh.indices[t + u((k + 1) % 3)];
      if ((mesh.positions[a] - mesh.positions[b]).norm() > reach) continue;
      neighbours[a].push_back(b);
      neighbours[b].push_back(a);
    }
  for (int pass = 0; pass < smoothing; ++pass) {
    std::vector<float> next(weights.size());
    for (std::size_t v = 0; v < n; ++v) {
      const float* own = &weights[v * joints];
      float* out = &next[v * joints];
      const float share = neighbours[v].empty() ? 0.0f : 0.5f / static_cast<float>(neighbours[v].size());
      const bool alone = neighbours[v].empty();
      for (std::size_t j = 0; j < joints; ++j) out[j] = (alone ? 1.0f : 0.5f) * own[j];
      for (const std::uint32_t other : neighbours[v])
        for (std::size_t j = 0; j < joints; ++j) out[j] += share * weights[other * joints + j];
    }
    weights = std::move(next);
  }
  Skinning skin;
  skin.joints.resize(n);
  skin.weights.resize(n);
  std::vector<int> order(joints);
  for (std::size_t v = 0; v < n; ++v) {
    const float* own = &weights[v * joints];
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + 4, order.end(),
                      [own](int a, int b) { return own[u(a)] > own[u(b)]; });
    float total = 0.0f;
    for (int k = 0; k < 4; ++k) total += own[u(order[u(k)])];
    for (int k = 0; k < 4; ++k) {
      const float value = own[u(order[u(k)])] / total;
      skin.joints[v][u(k)] = value > 0.0f ? static_cast<std::uint16_t>(order[u(k)]) : 0;
      skin.weights[v][k] = value;
    }
  }
  return skin;
}

Skinning rigid_skinning(std::size_t vertices, int joint) {
  Skinning skin;
  skin.joints.assign(vertices, {static_cast<std::uint16_t>(joint), 0, 0, 0});
  skin.weights.assign(vertices, Vec4(1, 0, 0, 0));
  return skin;
}

void append(Part& a, const Part& b) {
  const auto offset = static_cast<std::uint32_t>(a.mesh.positions.size());
  a.mesh.positions.insert(a.mesh.positions.end(), b.mesh.positions.begin(), b.mesh.positions.end());
  a.mesh.normals.insert(a.mesh.normals.end(), b.mesh.normals.begin(), b.mesh.normals.end());
  for (const std::uint32_t i : b.mesh.indices) a.mesh.indices.push_back(i + offset);
  a.uvs.insert(a.uvs.end(), b.uvs.begin(), b.uvs.end());
  a.skin.joints.insert(a.skin.joints.end(), b.skin.joints.begin(), b.skin.joints.end());
  a.skin.weights.insert(a.skin.weights.end(), b.skin.weights.begin(), b.skin.weights.end());
  for (std::size_t t = 0; t < a.targets.size(); ++t) {
    if (b.targets.empty())
      a.targets[t].resize(a.mesh.positions.size(), Vec3::Zero());
    else
      a.targets[t].insert(a.targets[t].end(), b.targets[t].begin(), b.targets[t].end());
  }
}

BodyParts make_body(const Rig& rig) {
  Bindings bindings;
  BodyParts body;
  body.clothing = make_shirt(rig, bindings);
  append(body.clothing, make_trousers(rig, bindings));
  append(body.clothing, make_shoes(rig, bindings));
  append(body.clothing, make_hair(rig));
  body.hands = make_hand(rig, bindings, "Left");
  append(body.hands, make_hand(rig, bindings, "Right"));
  return body;
}

}  // namespace orate::avatar::generator
