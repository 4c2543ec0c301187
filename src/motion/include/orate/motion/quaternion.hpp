// Rotation helpers shared by the motion code: Euler angles in any axis order (as BVH files store
// them), quaternion log/exp for angular velocities and blending, swing-twist decomposition.
//
//   using namespace orate::motion;
//   EulerOrder order{Axis::z, Axis::x, Axis::y};           // "Zrotation Xrotation Yrotation"
//   Quat q = quat_from_euler_degrees({30.0, -10.0, 5.0}, order);
//   Vec3 back = euler_degrees_from_quat(q, order);         // {30, -10, 5}
//   double deg = angle_between_degrees(q, Quat::Identity());
//
// Conventions: right-handed axes, column vectors, R = R_first * R_second * R_third for an Euler
// order {first, second, third} (the BVH convention: channels listed left to right are applied
// outermost first). Angles of the public Euler functions are in degrees.
#pragma once

#include <Eigen/Geometry>

#include <array>
#include <string_view>

namespace orate::motion {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;
using Mat3 = Eigen::Matrix3d;

enum class Axis { x = 0, y = 1, z = 2 };

// Three distinct axes, outermost first.
struct EulerOrder {
  Axis first = Axis::z;
  Axis second = Axis::x;
  Axis third = Axis::y;
  bool valid() const { return first != second && second != third && first != third; }
  bool operator==(const EulerOrder&) const = default;
};

Vec3 unit_axis(Axis axis);
char axis_letter(Axis axis);  // 'X', 'Y' or 'Z'

// angles = {first, second, third} in degrees.
Quat quat_from_euler_degrees(const Vec3& angles, EulerOrder order);

// Inverse of quat_from_euler_degrees: the second angle lies in [-90, 90], the others in
// (-180, 180]. At gimbal lock (second angle at +-90) the third angle is 0.
Vec3 euler_degrees_from_quat(const Quat& rotation, EulerOrder order);

// The Euler triple for `rotation` closest to `previous` (per-component distance), choosing between
// the two equivalent solutions and adding multiples of 360 degrees. Writers use it so that angle
// curves do not jump by 360 degrees between frames.
Vec3 euler_degrees_near(const Quat& rotation, EulerOrder order, const Vec3& previous);

// Smallest angle of the rotation taking a to b, in degrees ([0, 180]).
double angle_between_degrees(const Quat& a, const Quat& b);

// q or -q, whichever lies in the same hemisphere as `reference` (for blending and filtering).
Quat same_hemisphere(const Quat& q, const Quat& reference);

// Scaled-axis logarithm (axis * angle / 2, the quaternion log) and its inverse.
Vec3 quat_log(const Quat& q);
Quat quat_exp(const Vec3& half_scaled_axis);

// Angular velocity (rad/s, axis * rate, world frame of the rotations) taking `from` to `to` in
// `seconds` (> 0).
Vec3 angular_velocity(const Quat& from, const Quat& to, double seconds);

// q = swing * twist, where twist rotates about `twist_axis` (unit) and swing has no component
// about it.
struct SwingTwist {
  Quat swing;
  Quat twist;
};
SwingTwist swing_twist(const Quat& q, const Vec3& twist_axis);

// Spherical interpolation along the shorter arc, t in [0, 1].
Quat slerp_shortest(const Quat& a, const Quat& b, double t);

}  // namespace orate::motion
