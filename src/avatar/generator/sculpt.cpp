// Signed-distance sculpting and surface nets; see sculpt.hpp.
#include "sculpt.hpp"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace orate::avatar::generator {
namespace {

constexpr float kFar = 1e6f;
// How far outside a primitive's own bounds its influence is ignored, beyond the blend radii.
constexpr float kMargin = 0.005f;

float combine(float d, const Primitive& p, float s) {
  if (p.subtract) return -smooth_min(-d, s, p.blend);
  return smooth_min(d, s, p.blend);
}

// Where a primitive can change the field: within its own blend radius of its bounds, and within
// the largest blend radius of any primitive (a later smooth union blends with it there).
Box reach(const Primitive& p, float largest_blend) {
  return p.shape.bounds.grown(p.blend + largest_blend + kMargin);
}

// Corner c of a cell (bit 0: +x, bit 1: +y, bit 2: +z) relative to its first corner.
Vec3 corner_offset(int c) {
  return Eigen::Vector3i(c & 1, (c >> 1) & 1, c >> 2).cast<float>();
}

}  // namespace

float smooth_min(float a, float b, float k) {
  if (k <= 0.0f) return std::min(a, b);
  const float h = std::max(k - std::abs(a - b), 0.0f) / k;
  return std::min(a, b) - h * h * k * 0.25f;
}

float smoothstep(float edge0, float edge1, float x) {
  const float t = std::clamp((x - edge0) / (edge1 - edge0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

Shape round_cone(const Vec3& a, const Vec3& b, float radius_a, float radius_b) {
  Box bounds;
  bounds.extend(Box{a.array() - radius_a, a.array() + radius_a});
  bounds.extend(Box{b.array() - radius_b, b.array() + radius_b});
  const Vec3 axis = b - a;
  const float length = axis.norm();
  const Vec3 u = axis / length;
  // In the plane of the axis and the point: the tangent line of the two circles has the normal
  // (s, c); points whose projection along it falls beyond either tangent point are nearest a
  // sphere.
  const float s = (radius_a - radius_b) / length;
  const float c = std::sqrt(std::max(1.0f - s * s, 0.0f));
  return {[=](const Vec3& p) {
            const Vec3 q = p - a;
            const float x = q.dot(u);
            const float y = (q - x * u).norm();
            const float along = x * c - y * s;
            if (along < 0.0f) return std::hypot(x, y) - radius_a;
            if (along > length * c) return std::hypot(x - length, y) - radius_b;
            return s * x + c * y - radius_a;
          },
          bounds};
}

Shape sphere(const Vec3& centre, float radius) {
  return {[=](const Vec3& p) { return (p - centre).norm() - radius; },
          Box{centre.array() - radius, centre.array() + radius}};
}

Shape ellipsoid(const Vec3& centre, const Vec3& radii, const Eigen::Quaternionf& rotation) {
  const Eigen::Quaternionf inverse = rotation.conjugate();
  const float r = radii.maxCoeff();
  return {[=](const Vec3& p) {
            const Vec3 q = inverse * (p - centre);
            const float k0 = q.cwiseQuotient(radii).norm();
            const float k1 = q.cwiseQuotient(radii.cwiseProduct(radii)).norm();
            if (k1 <= 1e-12f) return -radii.minCoeff();
            return k0 * (k0 - 1.0f) / k1;
          },
          Box{centre.array() - r, centre.array() + r}};
}

Shape rounded_box(const Vec3& centre, const Vec3& half, float radius,
                  const Eigen::Quaternionf& rotation) {
  const Eigen::Quaternionf inverse = rotation.conjugate();
  const float r = half.norm() + radius;
  return {[=](const Vec3& p) {
            const Vec3 q = (inverse * (p - centre)).cwiseAbs() - half;
            return q.cwiseMax(0.0f).norm() + std::min(q.maxCoeff(), 0.0f) - radius;
          },
          Box{centre.array() - r, centre.array() + r}};
}

void Sculpt::add(Shape shape, float blend, int tag) {
  primitives_.push_back({std::move(shape), blend, false, tag});
  largest_blend_ = std::max(largest_blend_, blend);
}

void Sculpt::subtract(Shape shape, float blend) {
  primitives_.push_back({std::move(shape), blend, true, -1});
  largest_blend_ = std::max(largest_blend_, blend);
}

float Sculpt::distance(const Vec3& p) const {
  float d = kFar;
  for (const Primitive& primitive : primitives_)
    if (reach(primitive, largest_blend_).contains(p))
      d = combine(d, primitive, primitive.shape.distance(p));
  return d;
}

Vec3 Sculpt::gradient(const Vec3& p) const {
  constexpr float e = 2e-4f;
  Vec3 g;
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 step = Vec3::Zero();
    step[axis] = e;
    g[axis] = distance(p + step) - distance(p - step);
  }
  const float n = g.norm();
  return n > 0.0f ? Vec3(g / n) : Vec3::UnitY();
}

std::vector<Sculpt::Near> Sculpt::near(const Vec3& p, float within) const {
  std::vector<Near> out;
  for (const Primitive& primitive : primitives_) {
    if (primitive.subtract || primitive.tag < 0 || !primitive.shape.bounds.grown(within).contains(p))
      continue;
    const float d = primitive.shape.distance(p);
    if (d < within) out.push_back({primitive.tag, d});
  }
  return out;
}

Box Sculpt::bounds() const {
  Box box;
  for (const Primitive& primitive : primitives_)
    if (!primitive.subtract) box.extend(primitive.shape.bounds.grown(primitive.blend));
  return box;
}

RawMesh mesh_surface(const Sculpt& sculpt, float cell, std::size_t max_triangles) {
  // The grid: two cells of padding, so the surface never reaches its faces.
  const Box box = sculpt.bounds().grown(2.0f * cell);
  const Vec3 origin = box.min;
  const Eigen::Vector3i n =
      ((box.max - box.min) / cell).array().ceil().cast<int>() + Eigen::Array3i::Constant(1);
  const auto index = [&](int i, int j, int k) {
    return (static_cast<std::size_t>(k) * static_cast<std::size_t>(n.y()) +
            static_cast<std::size_t>(j)) * static_cast<std::size_t>(n.x()) +
           static_cast<std::size_t>(i);
  };
  std::vector<float> field(static_cast<std::size_t>(n.x()) * n.y() * n.z(), kFar);
  for (const Primitive& primitive : sculpt.primitives()) {
    const Box r = reach(primitive, sculpt.largest_blend());
    const Eigen::Vector3i lo =
        ((r.min - origin) / cell).array().floor().cast<int>().max(0);
    const Eigen::Vector3i hi =
        ((r.max - origin) / cell).array().ceil().cast<int>().min(n.array() - 1);
    for (int k = lo.z(); k <= hi.z(); ++k)
      for (int j = lo.y(); j <= hi.y(); ++j)
        for (int i = lo.x(); i <= hi.x(); ++i) {
          const Vec3 p = origin + Eigen::Vector3i(i, j, k).cast<float>() * cell;
          if (!r.contains(p)) continue;
          float& d = field[index(i, j, k)];
          d = combine(d, primitive, primitive.shape.distance(p));
        }
  }

  // Surface nets: one vertex per cell the surface crosses, at the mean of its edges' crossings.
  const Eigen::Vector3i c = n.array() - 1;
  const auto cell_index = [&](int i, int j, int k) {
    return (static_cast<std::size_t>(k) * static_cast<std::size_t>(c.y()) +
            static_cast<std::size_t>(j)) * static_cast<std::size_t>(c.x()) +
           static_cast<std::size_t>(i);
  };
  std::vector<std::int32_t> vertex_of(static_cast<std::size_t>(c.x()) * c.y() * c.z(), -1);
  RawMesh mesh;
  static constexpr int kEdges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                         {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (int k = 0; k < c.z(); ++k)
    for (int j = 0; j < c.y(); ++j)
      for (int i = 0; i < c.x(); ++i) {
        float d[8];
        int inside = 0;
        for (int corner = 0; corner < 8; ++corner) {
          d[corner] = field[index(i + (corner & 1), j + ((corner >> 1) & 1), k + (corner >> 2))];
          inside += d[corner] < 0.0f;
        }
        if (inside == 0 || inside == 8) continue;
        Vec3 sum = Vec3::Zero();
        int crossings = 0;
        for (const auto& edge : kEdges) {
          const float a = d[edge[0]], b = d[edge[1]];
          if ((a < 0.0f) == (b < 0.0f)) continue;
          const float t = a / (a - b);
          const Vec3 pa = corner_offset(edge[0]);
          const Vec3 pb = corner_offset(edge[1]);
          sum += pa + t * (pb - pa);
          ++crossings;
        }
        Vec3 p = origin + (Eigen::Vector3i(i, j, k).cast<float>() + sum / static_cast<float>(crossings)) * cell;
        // Two Newton steps onto the zero level, kept inside a cell of where they started.
        const Vec3 start = p;
        for (int step = 0; step < 2; ++step) {
          const float distance = sculpt.distance(p);
          p -= distance * sculpt.gradient(p);
        }
        if ((p - start).norm() > cell) p = start;
        vertex_of[cell_index(i, j, k)] = static_cast<std::int32_t>(mesh.positions.size());
        mesh.positions.push_back(p);
      }

  // One quad per grid edge the surface crosses, joining the four cells around it, facing out.
  std::vector<std::uint32_t> triangles;
  const auto quad = [&](std::int32_t a, std::int32_t b, std::int32_t cc, std::int32_t dd,
                        bool flip) {
    if (a < 0 || b < 0 || cc < 0 || dd < 0) return;
    if (flip) std::swap(b, dd);
    const auto& P = mesh.positions;
    const auto ua = static_cast<std::uint32_t>(a), ub = static_cast<std::uint32_t>(b),
               uc = static_cast<std::uint32_t>(cc), ud = static_cast<std::uint32_t>(dd);
    // Split along the shorter diagonal.
    if ((P[ua] - P[uc]).squaredNorm() <= (P[ub] - P[ud]).squaredNorm())
      triangles.insert(triangles.end(), {ua, ub, uc, ua, uc, ud});
    else
      triangles.insert(triangles.end(), {ua, ub, ud, ub, uc, ud});
  };
  for (int k = 1; k < c.z(); ++k)
    for (int j = 1; j < c.y(); ++j)
      for (int i = 1; i < c.x(); ++i) {
        const bool here = field[index(i, j, k)] < 0.0f;
        if (here != (field[index(i + 1, j, k)] < 0.0f))
          quad(vertex_of[cell_index(i, j - 1, k - 1)], vertex_of[cell_index(i, j, k - 1)],
               vertex_of[cell_index(i, j, k)], vertex_of[cell_index(i, j - 1, k)], !here);
        if (here != (field[index(i, j + 1, k)] < 0.0f))
          quad(vertex_of[cell_index(i - 1, j, k - 1)], vertex_of[cell_index(i - 1, j, k)],
               vertex_of[cell_index(i, j, k)], vertex_of[cell_index(i, j, k - 1)], !here);
        if (here != (field[index(i, j, k + 1)] < 0.0f))
          quad(vertex_of[cell_index(i - 1, j - 1, k)], vertex_of[cell_index(i, j - 1, k)],
               vertex_of[cell_index(i, j, k)], vertex_of[cell_index(i - 1, j, k)], !here);
      }

  // Simplify, then keep only the vertices still used.
  if (triangles.size() / 3 > max_triangles) {
    std::vector<std::uint32_t> simplified(triangles.size());
    simplified.resize(meshopt_simplify(simplified.data(), triangles.data(), triangles.size(),
                                       mesh.positions.front().data(), mesh.positions.size(),
                                       sizeof(Vec3), max_triangles * 3, 0.02f, 0, nullptr));
    triangles = std::move(simplified);
  }
  std::vector<std::uint32_t> remap(mesh.positions.size(), std::numeric_limits<std::uint32_t>::max());
  std::vector<Vec3> kept;
  for (std::uint32_t& v : triangles) {
    if (remap[v] == std::numeric_limits<std::uint32_t>::max()) {
      remap[v] = static_cast<std::uint32_t>(kept.size());
      kept.push_back(mesh.positions[v]);
    }
    v = remap[v];
  }
  mesh.positions = std::move(kept);
  mesh.indices = std::move(triangles);
  mesh.normals.reserve(mesh.positions.size());
  for (const Vec3& p : mesh.positions) mesh.normals.push_back(sculpt.gradient(p));
  return mesh;
}

std::vector<Vec3> mesh_normals(const std::vector<Vec3>& positions,
                               const std::vector<std::uint32_t>& indices) {
  std::vector<Vec3> normals(positions.size(), Vec3::Zero());
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const Vec3& a = positions[indices[t]];
    const Vec3 face = (positions[indices[t + 1]] - a).cross(positions[indices[t + 2]] - a);
    for (int k = 0; k < 3; ++k) normals[indices[t + static_cast<std::size_t>(k)]] += face;
  }
  for (Vec3& n : normals) {
    const float length = n.norm();
    n = length > 0.0f ? Vec3(n / length) : Vec3::UnitY();
  }
  return normals;
}

}  // namespace orate::avatar::generator
