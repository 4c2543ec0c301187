// Signed-distance sculpting for the generated avatar (not public): a surface is a list of
// primitives smoothly united or subtracted, sampled on a grid and meshed by surface nets.
//
//   Sculpt head;
//   head.add(ellipsoid({0, 1.62f, 0}, {0.075f, 0.1f, 0.095f}), 0.0f, kHead);
//   head.subtract(sphere(eye, 0.014f), 0.002f);
//   RawMesh mesh = mesh_surface(head, 0.0025f, 14000);   // at most 14,000 triangles
//
// Distances are in metres and negative inside. A primitive's tag (any int, -1 for none) lets the
// caller ask which primitives a vertex is near (skin weights, materials).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <vector>

namespace orate::avatar::generator {

using Vec3 = Eigen::Vector3f;

struct Box {
  Vec3 min = Vec3::Constant(1e9f);
  Vec3 max = Vec3::Constant(-1e9f);
  void extend(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void extend(const Box& b) {
    extend(b.min);
    extend(b.max);
  }
  Box grown(float by) const { return {min.array() - by, max.array() + by}; }
  bool contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

// A primitive's distance and the box outside which it is at least as far as the box's margin.
struct Shape {
  std::function<float(const Vec3&)> distance;
  Box bounds;
};

// Rounded cone between two spheres (a capsule when the radii agree).
Shape round_cone(const Vec3& a, const Vec3& b, float radius_a, float radius_b);
Shape sphere(const Vec3& centre, float radius);
// An ellipsoid with half-axes `radii` along the rotated frame's x, y, z (an approximate distance,
// exact on the surface, which is all the mesher needs).
Shape ellipsoid(const Vec3& centre, const Vec3& radii,
                const Eigen::Quaternionf& rotation = Eigen::Quaternionf::Identity());
// A box with half-sizes `half` rounded by `radius` (the result is `half + radius` from the centre).
Shape rounded_box(const Vec3& centre, const Vec3& half, float radius,
                  const Eigen::Quaternionf& rotation = Eigen::Quaternionf::Identity());

struct Primitive {
  Shape shape;
  float blend = 0.0f;  // smooth radius of its union (or subtraction) with what comes before
  bool subtract = false;
  int tag = -1;
};

class Sculpt {
 public:
  void add(Shape shape, float blend, int tag = -1);
  void subtract(Shape shape, float blend);
  float distance(const Vec3& p) const;
  Vec3 gradient(const Vec3& p) const;  // central differences, normalised
  // Each tagged primitive's own distance at p (a large value where p is outside its bounds).
  struct Near {
    int tag;
    float distance;
  };
  std::vector<Near> near(const Vec3& p, float within) const;
  Box bounds() const;  // of the added primitives
  const std::vector<Primitive>& primitives() const { return primitives_; }
  float largest_blend() const { return largest_blend_; }

 private:
  std::vector<Primitive> primitives_;
  float largest_blend_ = 0.0f;
};

struct RawMesh {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;  // unit, from the field's gradient
  std::vector<std::uint32_t> indices;
};

// Samples the sculpt every `cell` metres, meshes its zero level by surface nets (vertices
// projected onto the surface), simplifies to at most `max_triangles` and takes normals from the
// field. Deterministic.
RawMesh mesh_surface(const Sculpt& sculpt, float cell, std::size_t max_triangles);

// Area-weighted vertex normals of a triangle mesh.
std::vector<Vec3> mesh_normals(const std::vector<Vec3>& positions,
                               const std::vector<std::uint32_t>& indices);

float smooth_min(float a, float b, float k);
float smoothstep(float edge0, float edge1, float x);

}  // namespace orate::avatar::generator
