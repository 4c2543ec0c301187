// The generated avatar's head: skin (head and neck), teeth and tongue, eyeballs, and the 52
// ARKit blendshapes as deformation fields over them.
//
// The head is sculpted with its mouth a little open (so the lips are two surfaces), then the lips
// are pressed together for the rest pose. Every deformation reads a vertex's position in that
// sculpted ("open") state, where the upper and lower lips are apart, and moves its rest position.
// The lids are a shell concentric with each eyeball with an almond window cut from it; blinking
// and gaze slide the window's edges over the eyeball in the eye's spherical coordinates.
#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "generator.hpp"
#include "orate/face/arkit.hpp"

namespace orate::avatar::generator {
namespace {

using Quat = Eigen::Quaternionf;
using face::BlendShape;
constexpr float kPi = std::numbers::pi_v<float>;

std::size_t u(int i) { return static_cast<std::size_t>(i); }
float sq(float x) { return x * x; }

constexpr float kHeadCell = 0.0021f;
constexpr float kMouthCell = 0.0009f;
constexpr float kEyeRadius = 0.0125f;
constexpr float kLidRadius = 0.0152f;  // the lid shell round each eyeball
constexpr float kJawAngle = 0.24f;     // radians at jawOpen 1

// The almond window of one eye, in that eye's spherical coordinates: azimuth (outwards positive)
// and elevation, radians.
struct EyeWindow {
  float centre = 0.06f;  // azimuth of the window's middle
  float half_width = 0.95f;
  float upper = 0.42f;   // elevation of the upper lid's edge at the middle
  float lower = 0.33f;   // depth of the lower lid's edge at the middle
  float tilt = 0.05f;    // the outer corner sits higher

  float across(float azimuth) const { return std::clamp((azimuth - centre) / half_width, -1.0f, 1.0f); }
  float upper_edge(float azimuth) const {
    const float t = across(azimuth);
    return upper * std::sqrt(std::max(0.0f, 1.0f - t * t)) + tilt * t;
  }
  float lower_edge(float azimuth) const {
    const float t = across(azimuth);
    return -lower * std::sqrt(std::max(0.0f, 1.0f - t * t)) + tilt * t;
  }
  // Where the lids meet when closed: a third of the way up from the lower edge.
  float meeting(float azimuth) const {
    return lower_edge(azimuth) + 0.3f * (upper_edge(azimuth) - lower_edge(azimuth));
  }
};

struct Spherical {
  float radius, azimuth, elevation;
};

// A point in an eye's spherical coordinates; `side` is +1 for the left eye (at +x), -1 for the
// right, so the azimuth grows outwards for both.
Spherical to_eye(const Vec3& p, const Vec3& eye, float side) {
  const Vec3 q = p - eye;
  const float flat = std::hypot(q.x(), q.z());
  return {q.norm(), std::atan2(side * q.x(), q.z()), std::atan2(q.y(), flat)};
}

Vec3 from_eye(const Spherical& s, const Vec3& eye, float side) {
  const float c = std::cos(s.elevation);
  return eye + s.radius * Vec3(side * std::sin(s.azimuth) * c, std::sin(s.elevation),
                               std::cos(s.azimuth) * c);
}

// The landmarks the deformations use (rest-pose world coordinates).
struct Face {
  std::array<Vec3, 2> eyes;  // left, right
  float mouth_y = 0;         // the lips' parting line
  float mouth_half_width = 0.0235f;
  float mouth_gap = 0.0035f;  // half the sculpted opening at the middle
  Vec3 hinge;                 // the jaw's axis passes through it along x
  EyeWindow window;
  Shape upper_lip, lower_lip, slit, cavity;

  float gap(float x) const {
    return mouth_gap * std::sqrt(std::max(0.0f, 1.0f - sq(x / mouth_half_width)));
  }
  // How far the jaw opens the mouth at x: 1 at the middle, falling as an ellipse's profile to 0
  // at the ends of the hole between the lips (narrower than the lips: the slit cuts through them
  // to about 13 mm either side).
  static float opening(float x) { return std::sqrt(std::max(0.0f, 1.0f - sq(x / 0.0135f))); }
  // How much of a point (sculpted position) turns with the jaw.
  float jaw(const Vec3& o) const {
    const float back = smoothstep(0.085f, 0.01f, o.z());
    const float line = mouth_y + (hinge.y() - mouth_y) * back;
    const float width = 0.0025f + 0.012f * smoothstep(0.02f, 0.045f, std::abs(o.x()));
    const float below = 1.0f - smoothstep(-width, width, o.y() - line);
    // The neck stays: below the jaw only the skin under the chin, in front of the throat, turns.
    const float above_neck = std::max(smoothstep(1.47f, 1.5f, o.y()), smoothstep(0.045f, 0.075f, o.z()));
    const float turn = below * smoothstep(-0.015f, 0.02f, o.z()) * above_neck;
    // On the lips the two share the turn, so that the mouth opens as a lens and its corners stay
    // together: the lower lip takes (1 + opening) / 2 of it, the upper one the rest.
    const float on_lips = std::exp(-sq((o.y() - mouth_y) / 0.009f)) * smoothstep(0.075f, 0.09f, o.z()) *
                          (1.0f - smoothstep(mouth_half_width, mouth_half_width + 0.012f, std::abs(o.x())));
    const float share = 0.5f + (o.y() < mouth_y ? 0.5f : -0.5f) * opening(o.x());
    return turn + on_lips * (share - turn);
  }
  // Lips: 1 on them, fading over the skin round them; `upper` picks which one.
  float lip(const Vec3& o, bool upper) const {
    if ((o.y() > mouth_y) != upper) return 0.0f;
    return std::exp(-sq(sq(o.x() / 0.027f))) * std::exp(-sq((o.y() - mouth_y) / 0.011f)) *
           smoothstep(0.08f, 0.096f, o.z());
  }
  float lips(const Vec3& o) const { return lip(o, true) + lip(o, false); }
  // The mouth's surroundings (lips, chin top, cheeks near the corners).
  float mouth(const Vec3& o) const {
    return std::exp(-sq(o.x() / 0.036f) - sq((o.y() - mouth_y) / 0.024f)) *
           smoothstep(0.06f, 0.09f, o.z());
  }
  // Round one mouth corner (side +1 left).
  float corner(const Vec3& o, float side) const {
    const Vec3 c(side * (mouth_half_width + 0.001f), mouth_y, 0.094f);
    return std::exp(-(o - c).squaredNorm() / sq(0.013f)) * smoothstep(0.06f, 0.085f, o.z());
  }
  // One side of the lips: 1 on that side, 0.5 at the middle.
  static float half(const Vec3& o, float side) { return smoothstep(-0.012f, 0.012f, side * o.x()); }
  Vec3 jaw_turn(const Vec3& p, float angle) const {
    return hinge + Eigen::AngleAxisf(angle, Vec3::UnitX()) * (p - hinge) - p;
  }
  // Lid motion of one eye: elevation shifts of the upper and lower lid (radians, at the edge),
  // an azimuth shift of both.
  Vec3 lids(const Vec3& o, const Vec3& p, int eye, float upper, float lower,
            float sideways = 0.0f) const {
    const float side = eye == 0 ? 1.0f : -1.0f;
    const Spherical s = to_eye(o, eyes[u(eye)], side);
    if (s.radius > 0.034f) return Vec3::Zero();
    const float up = window.upper_edge(s.azimuth), low = window.lower_edge(s.azimuth);
    const float radial = 1.0f - smoothstep(0.019f, 0.032f, s.radius);
    const float beyond = 1.0f - smoothstep(window.half_width, window.half_width + 0.35f,
                                           std::abs(s.azimuth - window.centre));
    const float front = smoothstep(-0.4f, 0.2f, std::cos(s.azimuth) * std::cos(s.elevation));
    Spherical moved = to_eye(p, eyes[u(eye)], side);
    if (s.elevation > 0.5f * (up + low)) {
      const float fall = 1.0f - smoothstep(up + 0.05f, up + 0.75f, s.elevation);
      moved.elevation += upper * fall * radial * beyond * front;
    } else {
      const float fall = 1.0f - smoothstep(low - 0.05f, low - 0.6f, s.elevation);
      moved.elevation += lower * fall * radial * beyond * front;
    }
    moved.azimuth += sideways * radial * front;
    return from_eye(moved, eyes[u(eye)], side) - p;
  }
  // The lid travel that closes one eye at this azimuth (upper down, lower up; with 6% overlap).
  float upper_travel(const Vec3& o, int eye) const {
    const Spherical s = to_eye(o, eyes[u(eye)], eye == 0 ? 1.0f : -1.0f);
    return 1.06f * (window.meeting(s.azimuth) - window.upper_edge(s.azimuth));
  }
  float lower_travel(const Vec3& o, int eye) const {
    const Spherical s = to_eye(o, eyes[u(eye)], eye == 0 ? 1.0f : -1.0f);
    return 1.06f * (window.meeting(s.azimuth) - window.lower_edge(s.azimuth));
  }
};

Face make_face(const Rig& rig) {
  Face face;
  face.eyes = {rig.at("LeftEye"), rig.at("RightEye")};
  const Vec3 f(0.0f, face.eyes[0].y(), face.eyes[0].z());  // between the eyes
  face.mouth_y = f.y() - 0.076f;
  face.hinge = f + Vec3(0, -0.03f, -0.085f);
  face.upper_lip = ellipsoid(f + Vec3(0, -0.0705f, 0.009f), Vec3(0.0225f, 0.0055f, 0.0085f));
  face.lower_lip = ellipsoid(f + Vec3(0, -0.0825f, 0.008f), Vec3(0.0205f, 0.0065f, 0.0088f));
  face.slit = ellipsoid(Vec3(0, face.mouth_y, f.z() + 0.016f),
                        Vec3(face.mouth_half_width, face.mouth_gap, 0.014f));
  face.cavity = ellipsoid(Vec3(0, face.mouth_y - 0.001f, f.z() - 0.02f), Vec3(0.024f, 0.017f, 0.028f));
  return face;
}

// The window cut from one eye's lid shell (and everything in front of it).
Shape eye_window(const Face& face, int eye) {
  const Vec3 centre = face.eyes[u(eye)];
  const float side = eye == 0 ? 1.0f : -1.0f;
  const EyeWindow w = face.window;
  return {[=](const Vec3& p) {
            const Spherical s = to_eye(p, centre, side);
            const float angle =
                std::max({s.elevation - w.upper_edge(s.azimuth), w.lower_edge(s.azimuth) - s.elevation,
                          (std::abs(s.azimuth - w.centre) - w.half_width) * std::cos(s.elevation)});
            return std::max(s.radius * angle, s.radius - 0.03f);
          },
          Box{centre.array() - 0.03f, centre.array() + 0.03f}};
}

// The skin texture's projection: round the vertical axis through the head (u the direction, the
// face in the middle, the seam at the back) by height (v, the crown at the top).
constexpr float kPaintTop = 1.74f, kPaintBottom = 1.38f, kPaintAxisZ = 0.0f;

Vec2 head_uv(const Vec3& p) {
  const float azimuth = std::atan2(p.x(), p.z() - kPaintAxisZ);
  const float t = std::clamp((kPaintTop - p.y()) / (kPaintTop - kPaintBottom), 0.0f, 1.0f);
  return {0.5f + azimuth / (2.0f * kPi), t};
}

// Appends a copy of vertex v of `from` to `to` (position, normal, skin and target deltas) with
// the texture coordinates `uv`; `from` may be `to`. Returns its index in `to`.
std::uint32_t copy_vertex(const Part& from, std::uint32_t v, const Vec2& uv, Part& to) {
  const Vec3 position = from.mesh.positions[v], normal = from.mesh.normals[v];
  const auto joints = from.skin.joints[v];
  const Vec4 weights = from.skin.weights[v];
  const auto index = static_cast<std::uint32_t>(to.mesh.positions.size());
  to.mesh.positions.push_back(position);
  to.mesh.normals.push_back(normal);
  to.uvs.push_back(uv);
  to.skin.joints.push_back(joints);
  to.skin.weights.push_back(weights);
  for (std::size_t target = 0; target < from.targets.size(); ++target) {
    const Vec3 delta = from.targets[target][v];
    to.targets[target].push_back(delta);
  }
  return index;
}

// Gives the triangles across the seam at the back their own copies of the vertices on its near
// side with u past 1 (the texture repeats), so no triangle spans the whole texture.
void split_seam(Part& part) {
  std::vector<std::uint32_t> copy(part.mesh.positions.size(), ~0u);
  for (std::size_t t = 0; t + 2 < part.mesh.indices.size(); t += 3) {
    float lo = 1.0f, hi = 0.0f;
    for (int k = 0; k < 3; ++k) {
      const float x = part.uvs[part.mesh.indices[t + u(k)]].x();
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    if (hi - lo <= 0.5f) continue;
    for (int k = 0; k < 3; ++k) {
      std::uint32_t& v = part.mesh.indices[t + u(k)];
      if (part.uvs[v].x() >= 0.5f) continue;
      if (copy[v] == ~0u) copy[v] = copy_vertex(part, v, part.uvs[v] + Vec2(1.0f, 0.0f), part);
      v = copy[v];
    }
  }
}

// The paint at a point of the sculpted (open-mouthed) head: x the lips and the inside of the
// mouth, y the brows and the lash lines.
Vec2 paint_at(const Vec3& o, const Face& face) {
  const float on_lip = 1.0f - smoothstep(0.0004f, 0.0022f, std::min(face.upper_lip.distance(o),
                                                                   face.lower_lip.distance(o)));
  const float inside = 1.0f - smoothstep(0.001f, 0.003f, std::min(face.slit.distance(o),
                                                                  face.cavity.distance(o)));
  const float lip = std::max(on_lip * smoothstep(0.094f, 0.1f, o.z()), inside);
  float brow = 0.0f;
  for (int eye = 0; eye < 2; ++eye) {
    const float side = eye == 0 ? 1.0f : -1.0f;
    const Vec3 q = o - face.eyes[u(eye)];
    // A brow: an arc over the eye, thick at its inner end and tapering outwards.
    const float x = side * q.x() - 0.004f;
    const float arc = 0.0245f - 0.009f * sq((x + 0.004f) / 0.022f);
    const float thickness = 0.0034f - 0.0012f * std::clamp((x + 0.02f) / 0.042f, 0.0f, 1.0f);
    brow = std::max(brow, (1.0f - smoothstep(0.6f, 1.0f, std::abs(q.y() - arc) / thickness)) *
                              (1.0f - smoothstep(0.017f, 0.024f, std::abs(x + 0.002f))) *
                              smoothstep(0.075f, 0.095f, o.z()));
    // Lash lines along the lids' edges.
    const Spherical e = to_eye(o, face.eyes[u(eye)], side);
    if (e.radius < kLidRadius + 0.004f && std::cos(e.azimuth) > 0.0f) {
      const float across = std::abs(face.window.across(e.azimuth));
      const float above = e.elevation - face.window.upper_edge(e.azimuth);
      const float below = face.window.lower_edge(e.azimuth) - e.elevation;
      const float taper = 1.0f - smoothstep(0.75f, 1.0f, across);
      brow = std::max(brow, 0.9f * taper * (1.0f - smoothstep(0.06f, 0.16f, above)) *
                                smoothstep(-0.08f, -0.02f, above));
      brow = std::max(brow, 0.35f * taper * (1.0f - smoothstep(0.02f, 0.07f, below)) *
                                smoothstep(-0.08f, -0.02f, below));
    }
  }
  return {lip, brow};
}

// The paint over the skin texture (kSkinPaintSize squared, rows top first): each texel of the
// face's part finds the head's surface under it by marching in from outside.
std::vector<Vec2> paint_skin(const Sculpt& head, const Face& face) {
  const int n = kSkinPaintSize;
  std::vector<Vec2> paint(u(n * n), Vec2::Zero());
  for (int row = 0; row < n; ++row) {
    const float t = (static_cast<float>(row) + 0.5f) / static_cast<float>(n);
    const float y = kPaintTop - t * (kPaintTop - kPaintBottom);
    if (y < face.mouth_y - 0.035f || y > face.eyes[0].y() + 0.05f) continue;
    for (int column = 0; column < n; ++column) {
      const float azimuth = ((static_cast<float>(column) + 0.5f) / static_cast<float>(n) - 0.5f) * 2.0f * kPi;
      if (std::abs(azimuth) > 1.2f) continue;
      const Vec3 direction(std::sin(azimuth), 0.0f, std::cos(azimuth));
      const auto at = [&](float r) -> Vec3 { return Vec3(0, y, kPaintAxisZ) + r * direction; };
      float r = 0.2f;
      float d = head.distance(at(r));
      while (r > 0.0f && d > 0.0f) {
        const float step = std::clamp(d, 0.0004f, 0.004f);
        if (head.distance(at(r - step)) <= 0.0f) {
          float lo = r - step, hi = r;  // inside at lo, outside at hi
          for (int k = 0; k < 12; ++k) {
            const float mid = 0.5f * (lo + hi);
            (head.distance(at(mid)) <= 0.0f ? lo : hi) = mid;
          }
          r = hi;
          break;
        }
        r -= step;
        d = head.distance(at(r));
      }
      if (r > 0.0f) paint[u(row * n + column)] = paint_at(at(r), face);
    }
  }
  return paint;
}

Part make_skin(const Rig& rig, const Face& face, std::vector<Vec2>& paint) {
  const Vec3 f(0.0f, face.eyes[0].y(), face.eyes[0].z());
  Bindings bindings;
  const int spine2 = rig.joint("Spine2"), neck = rig.joint("Neck"), head = rig.joint("Head");
  const int bind = bindings.custom([=](const Vec3& p, Bindings::Weights& w, float scale) {
    // Below the collar the neck follows the chest; the head's own part, and everything in front
    // of the throat (the jaw), follows the head.
    const float on_head = std::max(smoothstep(1.46f, 1.51f, p.y()),
                                   smoothstep(0.02f, 0.06f, p.z()) * smoothstep(1.44f, 1.47f, p.y()));
    const float on_neck = (1.0f - on_head) * smoothstep(1.4f, 1.45f, p.y());
    w[u(head)] += scale * on_head;
    w[u(neck)] += scale * on_neck;
    w[u(spine2)] += scale * (1.0f - on_head - on_neck);
  });
  Sculpt s;
  s.add(ellipsoid(f + Vec3(0, 0.03f, -0.095f), Vec3(0.078f, 0.088f, 0.098f)), 0.0f, bind);
  s.add(ellipsoid(f + Vec3(0, -0.03f, -0.055f), Vec3(0.066f, 0.075f, 0.07f)), 0.03f, bind);
  s.add(ellipsoid(f + Vec3(0, 0.025f, -0.004f), Vec3(0.058f, 0.012f, 0.014f)), 0.02f, bind);
  for (int eye = 0; eye < 2; ++eye) {
    const float x = eye == 0 ? 1.0f : -1.0f;
    s.add(sphere(face.eyes[u(eye)], kLidRadius), 0.012f, bind);
    s.add(ellipsoid(f + Vec3(x * 0.042f, -0.02f, -0.015f), Vec3(0.022f, 0.016f, 0.02f)), 0.015f, bind);
    s.add(ellipsoid(f + Vec3(x * 0.077f, -0.008f, -0.095f), Vec3(0.011f, 0.029f, 0.019f),
                    Quat(Eigen::AngleAxisf(-0.26f, Vec3::UnitX()))),
          0.006f, bind);
    s.add(sphere(f + Vec3(x * 0.011f, -0.037f, 0.02f), 0.0075f), 0.005f, bind);
  }
  s.add(round_cone(f + Vec3(0, 0.005f, 0.012f), f + Vec3(0, -0.033f, 0.028f), 0.0065f, 0.0095f),
        0.008f, bind);
  s.add(ellipsoid(f + Vec3(0, -0.079f, -0.05f), Vec3(0.052f, 0.036f, 0.056f)), 0.025f, bind);
  s.add(ellipsoid(f + Vec3(0, -0.069f, -0.012f), Vec3(0.038f, 0.03f, 0.026f)), 0.015f, bind);
  s.add(face.upper_lip, 0.005f, bind);
  s.add(face.lower_lip, 0.005f, bind);
  s.add(ellipsoid(f + Vec3(0, -0.101f, -0.01f), Vec3(0.024f, 0.017f, 0.02f)), 0.012f, bind);
  s.add(round_cone(Vec3(0, 1.40f, -0.02f), Vec3(0, 1.53f, -0.015f), 0.056f, 0.05f), 0.03f, bind);
  for (int eye = 0; eye < 2; ++eye) s.subtract(eye_window(face, eye), 0.0015f);
  s.subtract(face.slit, 0.002f);
  s.subtract(face.cavity, 0.004f);
  Part part;
  part.mesh = mesh_surface(s, kHeadCell, 24000);
  part.skin = skin_weights(s, bindings, part.mesh, rig.skeleton.size(), 0.01f, 0);
  part.uvs.reserve(part.mesh.positions.size());
  for (const Vec3& o : part.mesh.positions) part.uvs.push_back(head_uv(o));
  split_seam(part);
  paint = paint_skin(s, face);
  return part;
}

// Short hair: a shell over the cranium, cut along a hairline that runs from the forehead down
// to the nape, clear of the ears; rigid on the head.
Part make_hair_part(const Rig& rig, const Face& face) {
  const Vec3 f(0.0f, face.eyes[0].y(), face.eyes[0].z());
  Sculpt s;
  s.add(ellipsoid(f + Vec3(0, 0.032f, -0.097f), Vec3(0.0845f, 0.095f, 0.1055f)), 0.0f, 0);
  // Below the hairline: a plane rising from the nape to the forehead.
  const Vec3 front = f + Vec3(0, 0.05f, 0.0f), back = f + Vec3(0, -0.035f, -0.19f);
  const Vec3 normal = Vec3(0, front.z() - back.z(), -(front.y() - back.y())).normalized();
  s.subtract(Shape{[=](const Vec3& p) { return (p - front).dot(normal); },
                   Box{Vec3(-0.2f, 1.3f, -0.3f), Vec3(0.2f, 1.9f, 0.3f)}},
             0.004f);
  for (const float x : {1.0f, -1.0f})
    s.subtract(sphere(f + Vec3(x * 0.08f, 0.0f, -0.095f), 0.028f), 0.006f);
  Part part;
  part.mesh = mesh_surface(s, 0.003f, 3000);
  part.uvs.assign(part.mesh.positions.size(), atlas::kHair);
  part.skin = rigid_skinning(part.mesh.positions.size(), rig.joint("Head"));
  return part;
}

// Upper and lower teeth (arches round the front of the mouth) and the tongue.
Part make_mouth(const Rig& rig, const Face& face, std::vector<float>& on_jaw) {
  const int head = rig.joint("Head");
  const auto arch = [](float y, float z_centre, float radius) {
    return Shape{[=](const Vec3& p) {
                   const float ring = std::abs(std::hypot(p.x(), p.z() - z_centre) - radius) - 0.0026f;
                   const float height = std::abs(p.y() - y) - 0.0043f;
                   const float front = z_centre + 0.004f - p.z();
                   return std::max({ring, height, front});
                 },
                 Box{Vec3(-radius - 0.004f, y - 0.006f, z_centre), Vec3(radius + 0.004f, y + 0.006f,
                                                                       z_centre + radius + 0.004f)}};
  };
  const float z = face.eyes[0].z();
  Part mouth;
  struct Piece {
    Shape shape;
    Vec2 uv;
    bool jaw;
  };
  const std::array<Piece, 3> pieces{{
      {arch(face.mouth_y + 0.0052f, z - 0.028f, 0.031f), atlas::kTeeth, false},
      {arch(face.mouth_y - 0.0055f, z - 0.03f, 0.029f), atlas::kTeeth, true},
      {ellipsoid(Vec3(0, face.mouth_y - 0.011f, z - 0.028f), Vec3(0.018f, 0.0065f, 0.022f)),
       atlas::kTongue, true},
  }};
  for (const Piece& piece : pieces) {
    Sculpt s;
    s.add(piece.shape, 0.0f, 0);
    Part part;
    part.mesh = mesh_surface(s, kMouthCell, 1000);
    part.uvs.assign(part.mesh.positions.size(), piece.uv);
    part.skin = rigid_skinning(part.mesh.positions.size(), head);
    on_jaw.insert(on_jaw.end(), part.mesh.positions.size(), piece.jaw ? 1.0f : 0.0f);
    if (mouth.mesh.positions.empty())
      mouth = std::move(part);
    else
      append(mouth, part);
  }
  return mouth;
}

// Both eyeballs: spheres with their poles forward, mapped onto the iris disc of the eye atlas.
Part make_eyes(const Rig& rig, const Face& face) {
  Part eyes;
  constexpr int kRings = 24, kSegments = 32;
  for (int eye = 0; eye < 2; ++eye) {
    const auto base = static_cast<std::uint32_t>(eyes.mesh.positions.size());
    const Vec3 centre = face.eyes[u(eye)];
    const auto add = [&](float polar, float around) {
      const Vec3 n(std::sin(polar) * std::cos(around), std::sin(polar) * std::sin(around),
                   std::cos(polar));
      eyes.mesh.positions.push_back(centre + kEyeRadius * n);
      eyes.mesh.normals.push_back(n);
      const float r = atlas::kIrisRadius * std::min(polar / (0.5f * kPi), 1.0f);
      eyes.uvs.push_back(atlas::kIrisCentre + r * Vec2(std::cos(around), -std::sin(around)));
    };
    add(0.0f, 0.0f);
    for (int ring = 1; ring < kRings; ++ring)
      for (int s = 0; s < kSegments; ++s)
        add(kPi * static_cast<float>(ring) / kRings, 2.0f * kPi * static_cast<float>(s) / kSegments);
    add(kPi, 0.0f);
    const auto at = [&](int ring, int s) {
      return base + 1u + static_cast<std::uint32_t>((ring - 1) * kSegments + (s % kSegments));
    };
    const std::uint32_t back = base + 1u + static_cast<std::uint32_t>((kRings - 1) * kSegments);
    for (int s = 0; s < kSegments; ++s) {
      eyes.mesh.indices.insert(eyes.mesh.indices.end(), {base, at(1, s), at(1, s + 1)});
      for (int ring = 1; ring + 1 < kRings; ++ring)
        eyes.mesh.indices.insert(eyes.mesh.indices.end(),
                                 {at(ring, s), at(ring + 1, s + 1), at(ring, s + 1), at(ring, s),
                                  at(ring + 1, s), at(ring + 1, s + 1)});
      eyes.mesh.indices.insert(eyes.mesh.indices.end(), {back, at(kRings - 1, s + 1), at(kRings - 1, s)});
    }
    const Skinning skin = rigid_skinning(eyes.mesh.positions.size() - base,
                                         rig.joint(eye == 0 ? "LeftEye" : "RightEye"));
    eyes.skin.joints.insert(eyes.skin.joints.end(), skin.joints.begin(), skin.joints.end());
    eyes.skin.weights.insert(eyes.skin.weights.end(), skin.weights.begin(), skin.weights.end());
  }
  return eyes;
}

// Turns of the eyeballs at weight 1 (radians): up and down, in and out.
constexpr float kGazeVertical = 0.44f;
constexpr float kGazeHorizontal = 0.52f;

// One blendshape's delta at a vertex: `o` its sculpted position, `p` its rest position, `normal`
// its rest normal, `on_jaw` how much of it turns with the jaw.
Vec3 shape_delta(BlendShape shape, const Face& face, const Vec3& o, const Vec3& p,
                 const Vec3& normal, float on_jaw) {
  const float upper = face.lip(o, true), lower = face.lip(o, false);
  switch (shape) {
    case BlendShape::eyeBlinkLeft:
    case BlendShape::eyeBlinkRight: {
      const int eye = shape == BlendShape::eyeBlinkLeft ? 0 : 1;
      return face.lids(o, p, eye, face.upper_travel(o, eye), face.lower_travel(o, eye));
    }
    case BlendShape::eyeSquintLeft:
    case BlendShape::eyeSquintRight: {
      const int eye = shape == BlendShape::eyeSquintLeft ? 0 : 1;
      const float side = eye == 0 ? 1.0f : -1.0f;
      const Vec3 cheek(side * 0.036f, face.eyes[0].y() - 0.022f, face.eyes[0].z() + 0.005f);
      return face.lids(o, p, eye, 0.15f * face.upper_travel(o, eye),
                       0.5f * face.lower_travel(o, eye)) +
             Vec3(0, 0.0025f, 0.001f) * std::exp(-(o - cheek).squaredNorm() / sq(0.012f));
    }
    case BlendShape::eyeWideLeft:
    case BlendShape::eyeWideRight:
      return face.lids(o, p, shape == BlendShape::eyeWideLeft ? 0 : 1, 0.16f, -0.05f);
    case BlendShape::eyeLookUpLeft:
    case BlendShape::eyeLookUpRight:
      return face.lids(o, p, shape == BlendShape::eyeLookUpLeft ? 0 : 1, 0.14f, 0.07f);
    case BlendShape::eyeLookDownLeft:
    case BlendShape::eyeLookDownRight:
      return face.lids(o, p, shape == BlendShape::eyeLookDownLeft ? 0 : 1, -0.2f, -0.07f);
    case BlendShape::eyeLookInLeft:
    case BlendShape::eyeLookInRight:
      return face.lids(o, p, shape == BlendShape::eyeLookInLeft ? 0 : 1, 0, 0, -0.08f);
    case BlendShape::eyeLookOutLeft:
    case BlendShape::eyeLookOutRight:
      return face.lids(o, p, shape == BlendShape::eyeLookOutLeft ? 0 : 1, 0, 0, 0.08f);
    case BlendShape::jawOpen:
      // The corners draw in a little as the mouth opens.
      return on_jaw * face.jaw_turn(p, kJawAngle) +
             face.corner(o, 1.0f) * Vec3(-0.004f, -0.002f, 0) +
             face.corner(o, -1.0f) * Vec3(0.004f, -0.002f, 0);
    case BlendShape::jawForward:
      return on_jaw * Vec3(0, 0, 0.007f);
    case BlendShape::jawLeft:
      return on_jaw * Vec3(0.007f, 0, 0);
    case BlendShape::jawRight:
      return on_jaw * Vec3(-0.007f, 0, 0);
    case BlendShape::mouthClose: {
      // With the jaw open the lips seal: the lower one rises three quarters of the way, the upper
      // one comes down the rest, so they meet where their rest contact has turned to (the way
      // being the lens-shaped opening's height there).
      return (0.25f * upper - 0.75f * lower) * face.opening(o.x()) * face.jaw_turn(p, kJawAngle);
    }
    case BlendShape::mouthFunnel: {
      const float m = face.lips(o);
      return m * Vec3(-0.22f * o.x(), 0.0f, 0.007f) + upper * Vec3(0, 0.0025f, 0.001f) +
             lower * Vec3(0, -0.0035f, 0.001f);
    }
    case BlendShape::mouthPucker: {
      const float m = face.lips(o) + 0.4f * face.mouth(o);
      return m * Vec3(-0.3f * o.x(), -0.15f * (o.y() - face.mouth_y), 0.008f);
    }
    case BlendShape::mouthLeft:
      return face.mouth(o) * Vec3(0.01f, 0, -0.001f);
    case BlendShape::mouthRight:
      return face.mouth(o) * Vec3(-0.01f, 0, -0.001f);
    case BlendShape::mouthSmileLeft:
    case BlendShape::mouthSmileRight: {
      const float side = shape == BlendShape::mouthSmileLeft ? 1.0f : -1.0f;
      const Vec3 cheek(side * 0.04f, face.mouth_y + 0.042f, face.eyes[0].z() - 0.01f);
      return face.corner(o, side) * Vec3(side * 0.006f, 0.009f, -0.004f) +
             std::exp(-(o - cheek).squaredNorm() / sq(0.016f)) * Vec3(0, 0.004f, 0.002f);
    }
    case BlendShape::mouthFrownLeft:
    case BlendShape::mouthFrownRight: {
      const float side = shape == BlendShape::mouthFrownLeft ? 1.0f : -1.0f;
      return face.corner(o, side) * Vec3(side * 0.0015f, -0.008f, -0.001f);
    }
    case BlendShape::mouthDimpleLeft:
    case BlendShape::mouthDimpleRight: {
      const float side = shape == BlendShape::mouthDimpleLeft ? 1.0f : -1.0f;
      return face.corner(o, side) * Vec3(side * 0.003f, 0.001f, -0.007f);
    }
    case BlendShape::mouthStretchLeft:
    case BlendShape::mouthStretchRight: {
      const float side = shape == BlendShape::mouthStretchLeft ? 1.0f : -1.0f;
      return face.corner(o, side) * Vec3(side * 0.008f, -0.004f, -0.003f) +
             lower * Face::half(o, side) * Vec3(0, -0.003f, 0);
    }
    case BlendShape::mouthRollLower:
      return lower * Vec3(0, 0.003f, -0.006f);
    case BlendShape::mouthRollUpper:
      return upper * Vec3(0, -0.003f, -0.006f);
    case BlendShape::mouthShrugLower:
      return (lower + 0.5f * on_jaw * face.mouth(o)) * Vec3(0, 0.004f, 0.002f);
    case BlendShape::mouthShrugUpper:
      return upper * Vec3(0, 0.003f, 0.001f);
    case BlendShape::mouthPressLeft:
    case BlendShape::mouthPressRight: {
      const float side = shape == BlendShape::mouthPressLeft ? 1.0f : -1.0f;
      const float h = Face::half(o, side);
      return h * (upper * Vec3(0, -0.002f, -0.0015f) + lower * Vec3(0, 0.002f, -0.0015f)) +
             face.corner(o, side) * Vec3(side * 0.0015f, 0, 0);
    }
    case BlendShape::mouthLowerDownLeft:
    case BlendShape::mouthLowerDownRight:
      return lower * Face::half(o, shape == BlendShape::mouthLowerDownLeft ? 1.0f : -1.0f) *
             Vec3(0, -0.007f, 0.001f);
    case BlendShape::mouthUpperUpLeft:
    case BlendShape::mouthUpperUpRight:
      return upper * Face::half(o, shape == BlendShape::mouthUpperUpLeft ? 1.0f : -1.0f) *
             Vec3(0, 0.007f, 0.001f);
    case BlendShape::browDownLeft:
    case BlendShape::browDownRight: {
      const int eye = shape == BlendShape::browDownLeft ? 0 : 1;
      const float side = eye == 0 ? 1.0f : -1.0f;
      const Vec3 brow = face.eyes[u(eye)] + Vec3(side * -0.006f, 0.024f, 0.01f);
      return std::exp(-sq((o.x() - brow.x()) / 0.02f) - sq((o.y() - brow.y()) / 0.013f)) *
             smoothstep(0.07f, 0.095f, o.z()) * Vec3(-side * 0.003f, -0.006f, 0.001f);
    }
    case BlendShape::browInnerUp: {
      float m = 0.0f;
      for (int eye = 0; eye < 2; ++eye) {
        const float side = eye == 0 ? 1.0f : -1.0f;
        const Vec3 brow = face.eyes[u(eye)] + Vec3(side * -0.014f, 0.025f, 0.012f);
        m += std::exp(-sq((o.x() - brow.x()) / 0.013f) - sq((o.y() - brow.y()) / 0.014f));
      }
      return std::min(m, 1.0f) * smoothstep(0.07f, 0.095f, o.z()) * Vec3(0, 0.008f, 0);
    }
    case BlendShape::browOuterUpLeft:
    case BlendShape::browOuterUpRight: {
      const int eye = shape == BlendShape::browOuterUpLeft ? 0 : 1;
      const float side = eye == 0 ? 1.0f : -1.0f;
      const Vec3 brow = face.eyes[u(eye)] + Vec3(side * 0.018f, 0.022f, 0.0f);
      return std::exp(-sq((o.x() - brow.x()) / 0.014f) - sq((o.y() - brow.y()) / 0.013f)) *
             smoothstep(0.05f, 0.08f, o.z()) * Vec3(0, 0.008f, 0);
    }
    case BlendShape::cheekPuff: {
      float m = 0.0f;
      for (const float side : {1.0f, -1.0f}) {
        const Vec3 cheek(side * 0.042f, face.mouth_y + 0.012f, face.eyes[0].z() - 0.02f);
        m += std::exp(-(o - cheek).squaredNorm() / sq(0.02f));
      }
      return std::min(m, 1.0f) * 0.012f * normal;
    }
    case BlendShape::cheekSquintLeft:
    case BlendShape::cheekSquintRight: {
      const int eye = shape == BlendShape::cheekSquintLeft ? 0 : 1;
      const float side = eye == 0 ? 1.0f : -1.0f;
      const Vec3 cheek = face.eyes[u(eye)] + Vec3(side * 0.008f, -0.024f, 0.002f);
      return std::exp(-(o - cheek).squaredNorm() / sq(0.013f)) * Vec3(0, 0.004f, 0.0015f) +
             face.lids(o, p, eye, 0.0f, 0.15f * face.lower_travel(o, eye));
    }
    case BlendShape::noseSneerLeft:
    case BlendShape::noseSneerRight: {
      const float side = shape == BlendShape::noseSneerLeft ? 1.0f : -1.0f;
      const Vec3 nose(side * 0.013f, face.eyes[0].y() - 0.033f, face.eyes[0].z() + 0.016f);
      return std::exp(-(o - nose).squaredNorm() / sq(0.009f)) * Vec3(side * 0.001f, 0.004f, 0) +
             upper * Face::half(o, side) * Vec3(0, 0.0012f, 0);
    }
    case BlendShape::tongueOut:
      return Vec3::Zero();  // only the tongue moves (make_head)
    default:
      return Vec3::Zero();
  }
}

// Takes the triangles inside the mouth (every corner on the cavity's wall, in the sculpted
// state) out of the skin into their own part in the inside-of-the-mouth colour; both keep only
// the vertices they use.
Part split_interior(Part& skin, const std::vector<Vec3>& open, const Face& face) {
  const std::size_t n = skin.mesh.positions.size();
  std::vector<bool> inside(n);
  for (std::size_t v = 0; v < n; ++v) inside[v] = face.cavity.distance(open[v]) < 0.0015f;
  Part parts[2];  // skin, interior
  std::vector<std::uint32_t> index[2] = {std::vector<std::uint32_t>(n, ~0u),
                                          std::vector<std::uint32_t>(n, ~0u)};
  for (Part& part : parts) part.targets.resize(skin.targets.size());
  const auto& indices = skin.mesh.indices;
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const int which = inside[indices[t]] && inside[indices[t + 1]] && inside[indices[t + 2]];
    Part& part = parts[which];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = indices[t + u(k)];
      std::uint32_t& mapped = index[which][v];
      if (mapped == ~0u) mapped = copy_vertex(skin, v, which ? atlas::kGums : skin.uvs[v], part);
      part.mesh.indices.push_back(mapped);
    }
  }
  skin = std::move(parts[0]);
  return std::move(parts[1]);
}

}  // namespace

Part make_hair(const Rig& rig) { return make_hair_part(rig, make_face(rig)); }

HeadParts make_head(const Rig& rig) {
  const Face face = make_face(rig);
  HeadParts head;
  head.skin = make_skin(rig, face, head.skin_paint);
  std::vector<float> on_jaw;
  head.mouth = make_mouth(rig, face, on_jaw);
  head.eyes = make_eyes(rig, face);

  // The sculpted positions, then the lips pressed together for the rest pose.
  const std::vector<Vec3> skin_open = head.skin.mesh.positions;
  for (Vec3& p : head.skin.mesh.positions) {
    const float gap = face.gap(p.x());
    if (gap <= 0.0f) continue;
    const float dy = p.y() - face.mouth_y;
    const float near = (1.0f - smoothstep(0.004f, 0.018f, std::abs(dy) - gap)) *
                       smoothstep(0.07f, 0.088f, p.z());
    p.y() -= (dy > 0.0f ? 1.0f : -1.0f) * (gap + 0.0003f) * near;
  }

  const int count = static_cast<int>(face::kBlendShapeCount);
  head.skin.targets.assign(u(count), {});
  head.mouth.targets.assign(u(count), {});
  head.eyes.targets.assign(u(count), {});
  for (int t = 0; t < count; ++t) {
    const auto shape = static_cast<BlendShape>(t);
    auto& skin = head.skin.targets[u(t)];
    skin.resize(skin_open.size());
    for (std::size_t v = 0; v < skin.size(); ++v)
      skin[v] = shape_delta(shape, face, skin_open[v], head.skin.mesh.positions[v],
                            head.skin.mesh.normals[v], face.jaw(skin_open[v]));
    auto& mouth = head.mouth.targets[u(t)];
    mouth.resize(head.mouth.mesh.positions.size(), Vec3::Zero());
    for (std::size_t v = 0; v < mouth.size(); ++v) {
      const Vec3& p = head.mouth.mesh.positions[v];
      switch (shape) {
        case BlendShape::jawOpen: mouth[v] = on_jaw[v] * face.jaw_turn(p, kJawAngle); break;
        case BlendShape::jawForward: mouth[v] = on_jaw[v] * Vec3(0, 0, 0.007f); break;
        case BlendShape::jawLeft: mouth[v] = on_jaw[v] * Vec3(0.007f, 0, 0); break;
        case BlendShape::jawRight: mouth[v] = on_jaw[v] * Vec3(-0.007f, 0, 0); break;
        case BlendShape::tongueOut:
          // Only the tongue (on the jaw and below the lower teeth's top) slides out.
          if (on_jaw[v] > 0.0f && head.mouth.uvs[v] == atlas::kTongue)
            mouth[v] = smoothstep(face.eyes[0].z() - 0.05f, face.eyes[0].z() - 0.01f, p.z()) *
                       Vec3(0, -0.003f, 0.03f);
          break;
        default: break;
      }
    }
    // Eyeballs: only the gaze turns them.
    auto& eyes = head.eyes.targets[u(t)];
    eyes.resize(head.eyes.mesh.positions.size(), Vec3::Zero());
    const auto turn = [&](int eye, const Vec3& axis, float angle) {
      const std::size_t per_eye = eyes.size() / 2;
      const Vec3& centre = face.eyes[u(eye)];
      for (std::size_t v = per_eye * u(eye); v < per_eye * u(eye + 1); ++v) {
        const Vec3& p = head.eyes.mesh.positions[v];
        eyes[v] = centre + Eigen::AngleAxisf(angle, axis) * (p - centre) - p;
      }
    };
    switch (shape) {
      case BlendShape::eyeLookUpLeft: turn(0, -Vec3::UnitX(), kGazeVertical); break;
      case BlendShape::eyeLookUpRight: turn(1, -Vec3::UnitX(), kGazeVertical); break;
      case BlendShape::eyeLookDownLeft: turn(0, Vec3::UnitX(), kGazeVertical); break;
      case BlendShape::eyeLookDownRight: turn(1, Vec3::UnitX(), kGazeVertical); break;
      // In turns the left eye towards -x, the right towards +x; out the other way.
      case BlendShape::eyeLookInLeft: turn(0, -Vec3::UnitY(), kGazeHorizontal); break;
      case BlendShape::eyeLookOutLeft: turn(0, Vec3::UnitY(), kGazeHorizontal); break;
      case BlendShape::eyeLookInRight: turn(1, Vec3::UnitY(), kGazeHorizontal); break;
      case BlendShape::eyeLookOutRight: turn(1, -Vec3::UnitY(), kGazeHorizontal); break;
      default: break;
    }
  }
  append(head.mouth, split_interior(head.skin, skin_open, face));
  return head;
}

}  // namespace orate::avatar::generator
