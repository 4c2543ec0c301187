#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "orate/motion/quaternion.hpp"

namespace orate::motion {
namespace {

constexpr double kAngleToleranceDegrees = 1e-7;

std::vector<EulerOrder> all_orders() {
  std::vector<EulerOrder> orders;
  for (Axis a : {Axis::x, Axis::y, Axis::z})
    for (Axis b : {Axis::x, Axis::y, Axis::z})
      for (Axis c : {Axis::x, Axis::y, Axis::z})
        if (EulerOrder{a, b, c}.valid()) orders.push_back({a, b, c});
  return orders;
}

TEST(Quaternion, EulerMatchesMatrixProductInListedOrder) {
  const EulerOrder zxy{Axis::z, Axis::x, Axis::y};
  const Quat q = quat_from_euler_degrees({30, 20, 10}, zxy);
  const Mat3 expected = (Eigen::AngleAxisd(30 * std::numbers::pi / 180, Vec3::UnitZ()) *
                         Eigen::AngleAxisd(20 * std::numbers::pi / 180, Vec3::UnitX()) *
                         Eigen::AngleAxisd(10 * std::numbers::pi / 180, Vec3::UnitY()))
                            .toRotationMatrix();
  EXPECT_TRUE(q.toRotationMatrix().isApprox(expected, 1e-12));
}

TEST(Quaternion, EulerRoundTripsInEveryOrder) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> outer(-179.0, 179.0);
  std::uniform_real_distribution<double> middle(-89.0, 89.0);
  const auto orders = all_orders();
  ASSERT_EQ(orders.size(), 6u);
  for (const EulerOrder& order : orders) {
    for (int i = 0; i < 200; ++i) {
      const Vec3 angles{outer(rng), middle(rng), outer(rng)};
      const Vec3 back = euler_degrees_from_quat(quat_from_euler_degrees(angles, order), order);
      EXPECT_NEAR((back - angles).norm(), 0.0, kAngleToleranceDegrees)
          << axis_letter(order.first) << axis_letter(order.second) << axis_letter(order.third);
    }
  }
}

TEST(Quaternion, GimbalLockStillGivesTheSameRotation) {
  for (const EulerOrder& order : all_orders()) {
    for (double middle : {90.0, -90.0}) {
      const Quat q = quat_from_euler_degrees({40, middle, 25}, order);
      const Vec3 angles = euler_degrees_from_quat(q, order);
      EXPECT_NEAR(std::abs(angles[1]), 90.0, 1e-4);
      EXPECT_LT(angle_between_degrees(quat_from_euler_degrees(angles, order), q), 1e-5);
    }
  }
}

TEST(Quaternion, NearestEulerAvoidsJumps) {
  const EulerOrder order{Axis::z, Axis::y, Axis::x};
  // A spin past 180 degrees about Z: principal angles wrap to -179, the nearest stay at 181.
  const Quat q = quat_from_euler_degrees({181, 0, 0}, order);
  EXPECT_NEAR(euler_degrees_from_quat(q, order)[0], -179.0, 1e-9);
  EXPECT_NEAR(euler_degrees_near(q, order, {179, 0, 0})[0], 181.0, 1e-9);
  // The alternate solution (a+180, 180-b, c+180) is chosen when it is nearer.
  const Vec3 previous{170, 100, 10};
  const Quat r = quat_from_euler_degrees(previous, order);
  const Vec3 near = euler_degrees_near(r, order, previous);
  EXPECT_NEAR((near - previous).norm(), 0.0, 1e-7);
}

TEST(Quaternion, LogExpAndAngularVelocity) {
  const Quat q(Eigen::AngleAxisd(0.8, Vec3(1, 2, 3).normalized()));
  EXPECT_NEAR(quat_log(q).norm(), 0.4, 1e-12);
  EXPECT_LT(angle_between_degrees(quat_exp(quat_log(q)), q), 1e-9);
  EXPECT_LT(angle_between_degrees(quat_exp(Vec3::Zero()), Quat::Identity()), 1e-12);
  const Quat from(Eigen::AngleAxisd(0.2, Vec3::UnitY()));
  const Quat to = Quat(Eigen::AngleAxisd(0.5, Vec3::UnitY())) * from;
  const Vec3 omega = angular_velocity(from, to, 0.25);
  EXPECT_TRUE(omega.isApprox(Vec3(0, 2.0, 0), 1e-9));
}

TEST(Quaternion, SwingTwistRecomposes) {
  const Quat twist(Eigen::AngleAxisd(0.7, Vec3::UnitX()));
  const Quat swing(Eigen::AngleAxisd(0.4, Vec3(0, 1, 1).normalized()));
  const SwingTwist parts = swing_twist(swing * twist, Vec3::UnitX());
  EXPECT_LT(angle_between_degrees(parts.twist, twist), 1e-7);
  EXPECT_LT(angle_between_degrees(parts.swing, swing), 1e-7);
  EXPECT_NEAR(parts.swing.vec().dot(Vec3::UnitX()), 0.0, 1e-12);
}

TEST(Quaternion, SlerpTakesTheShortArc) {
  const Quat a = Quat::Identity();
  const Quat b(Eigen::AngleAxisd(0.6, Vec3::UnitZ()));
  const Quat negated(-b.w(), -b.x(), -b.y(), -b.z());
  EXPECT_NEAR(angle_between_degrees(slerp_shortest(a, negated, 0.5), a), 0.3 * 180 / std::numbers::pi,
              1e-9);
  EXPECT_GT(same_hemisphere(negated, a).w(), 0.0);
}

}  // namespace
}  // namespace orate::motion
