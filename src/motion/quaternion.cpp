#include "orate/motion/quaternion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace orate::motion {

namespace {

constexpr double kDegrees = 180.0 / std::numbers::pi;
constexpr double kRadians = std::numbers::pi / 180.0;

int index(Axis axis) { return static_cast<int>(axis); }

// Brings an angle in degrees to the copy nearest `target` (adding multiples of 360).
double unwrap_near(double angle, double target) {
  return angle + 360.0 * std::round((target - angle) / 360.0);
}

}  // namespace

Vec3 unit_axis(Axis axis) { return Vec3::Unit(index(axis)); }

char axis_letter(Axis axis) { return "XYZ"[index(axis)]; }

Quat quat_from_euler_degrees(const Vec3& angles, EulerOrder order) {
  return Quat(Eigen::AngleAxisd(angles[0] * kRadians, unit_axis(order.first)) *
              Eigen::AngleAxisd(angles[1] * kRadians, unit_axis(order.second)) *
              Eigen::AngleAxisd(angles[2] * kRadians, unit_axis(order.third)));
}

Vec3 euler_degrees_from_quat(const Quat& rotation, EulerOrder order) {
  const Mat3 m = rotation.normalized().toRotationMatrix();
  const int i = index(order.first);
  const int j = index(order.second);
  const int k = index(order.third);
  // +1 when (i, j, k) is a cyclic permutation of (x, y, z), -1 otherwise: it sets the signs of
  // the matrix entries below (derived from R = R_i(a) R_j(b) R_k(c)).
  const double parity = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const double sin_b = std::clamp(parity * m(i, k), -1.0, 1.0);
  double a = 0.0;
  double b = std::asin(sin_b);
  double c = 0.0;
  if (std::abs(sin_b) < 1.0 - 1e-12) {
    a = std::atan2(-parity * m(j, k), m(k, k));
    c = std::atan2(-parity * m(i, j), m(i, i));
  } else {
    // Gimbal lock: only a + c (or a - c) is defined; put it all in a. R_i(a) = R * R_j(b)^T.
    const Mat3 first = m * Eigen::AngleAxisd(b, Vec3::Unit(j)).toRotationMatrix().transpose();
    const int next = (i + 1) % 3;
    const int after = (i + 2) % 3;
    a = std::atan2(first(after, next), first(next, next));
  }
  return {a * kDegrees, b * kDegrees, c * kDegrees};
}

Vec3 euler_degrees_near(const Quat& rotation, EulerOrder order, const Vec3& previous) {
  const Vec3 primary = euler_degrees_from_quat(rotation, order);
  // R_i(a) R_j(b) R_k(c) == R_i(a + 180) R_j(180 - b) R_k(c + 180) for any Tait-Bryan order.
  const Vec3 alternate{primary[0] + 180.0, 180.0 - primary[1], primary[2] + 180.0};
  auto unwrapped = [&](const Vec3& angles) {
    return Vec3{unwrap_near(angles[0], previous[0]), unwrap_near(angles[1], previous[1]),
                unwrap_near(angles[2], previous[2])};
  };
  const Vec3 first = unwrapped(primary);
  const Vec3 second = unwrapped(alternate);
  return (first - previous).squaredNorm() <= (second - previous).squaredNorm() ? first : second;
}

double angle_between_degrees(const Quat& a, const Quat& b) {
  // atan2 of the relative rotation stays exact for tiny angles, where acos(dot) loses half the
  // digits.
  const Quat relative = a.normalized().conjugate() * b.normalized();
  return 2.0 * std::atan2(relative.vec().norm(), std::abs(relative.w())) * kDegrees;
}

Quat same_hemisphere(const Quat& q, const Quat& reference) {
  return q.dot(reference) < 0.0 ? Quat(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

Vec3 quat_log(const Quat& q) {
  const Quat unit = q.w() < 0.0 ? Quat(-q.w(), -q.x(), -q.y(), -q.z()) : q;
  const Vec3 v = unit.vec();
  const double sin_half = v.norm();
  if (sin_half < 1e-12) return v;  // first order: log(q) ~ v near the identity
  const double half_angle = std::atan2(sin_half, unit.w());
  return v * (half_angle / sin_half);
}

Quat quat_exp(const Vec3& half_scaled_axis) {
  const double half_angle = half_scaled_axis.norm();
  if (half_angle < 1e-12) return Quat(1.0, half_scaled_axis.x(), half_scaled_axis.y(),
                                      half_scaled_axis.z()).normalized();
  const Vec3 v = half_scaled_axis * (std::sin(half_angle) / half_angle);
  return Quat(std::cos(half_angle), v.x(), v.y(), v.z());
}

Vec3 angular_velocity(const Quat& from, const Quat& to, double seconds) {
  const Quat delta = to * from.conjugate();
  return 2.0 * quat_log(delta) / seconds;
}

SwingTwist swing_twist(const Quat& q, const Vec3& twist_axis) {
  const Vec3 projection = twist_axis * q.vec().dot(twist_axis);
  Quat twist(q.w(), projection.x(), projection.y(), projection.z());
  if (twist.squaredNorm() < 1e-24) {
    twist = Quat::Identity();  // a 180-degree swing: the twist is undefined, take none
  } else {
    twist.normalize();
  }
  return {q * twist.conjugate(), twist};
}

Quat slerp_shortest(const Quat& a, const Quat& b, double t) {
  return a.slerp(t, same_hemisphere(b, a));
}

}  // namespace orate::motion
