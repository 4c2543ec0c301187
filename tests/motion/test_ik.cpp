#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "motion_test_support.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/ik.hpp"

namespace orate::motion {
namespace {

using ::testing::HasSubstr;

// Positions and lengths are metres on the test skeleton: a solve is exact up to rounding.
constexpr double kPositionTolerance = 1e-9;
constexpr double kAngleToleranceDegrees = 1e-6;

std::size_t u(int i) {
  return static_cast<std::size_t>(i);
}

struct Leg {
  Skeleton skeleton = test::make_mixamo_skeleton();
  BoneMap bones = map_bones(skeleton);
  TwoBoneChain chain{bones.require(Bone::left_upper_leg), bones.require(Bone::left_lower_leg),
                     bones.require(Bone::left_foot)};
  int toes = bones.require(Bone::left_toes);
  const Vec3& at(const std::vector<Transform>& world, int joint) const {
    return world[u(joint)].position;
  }
};

// Knees bent forward (+Z, the skeleton's facing) by `knee` degrees, the foot turned back flat.
Pose crouch(const Leg& leg, double knee) {
  Pose pose = leg.skeleton.rest_pose();
  pose.rotations[u(leg.chain.upper)] = quat_from_euler_degrees({0, -knee / 2, 0}, EulerOrder{});
  pose.rotations[u(leg.chain.lower)] = quat_from_euler_degrees({0, knee, 0}, EulerOrder{});
  pose.rotations[u(leg.chain.end)] = quat_from_euler_degrees({0, -knee / 2, 0}, EulerOrder{});
  return pose;
}

// Signed distance of the knee from the hip-ankle line along `forward` (positive: bent forward).
double knee_bend(const Leg& leg, const std::vector<Transform>& world, const Vec3& forward) {
  const Vec3 hip = leg.at(world, leg.chain.upper);
  const Vec3 axis = (leg.at(world, leg.chain.end) - hip).normalized();
  const Vec3 knee = leg.at(world, leg.chain.lower) - hip;
  return (knee - knee.dot(axis) * axis).dot(forward);
}

TEST(TwoBoneIk, ReachesTargetsKeepingLengthsFootOrientationAndKneePlane) {
  const Leg leg;
  const Pose start = crouch(leg, 30.0);
  const std::vector<Transform> before = forward_kinematics(leg.skeleton, start);
  const Vec3 hip = leg.at(before, leg.chain.upper);
  const Vec3 knee0 = leg.at(before, leg.chain.lower);
  const Vec3 ankle0 = leg.at(before, leg.chain.end);
  const Vec3 axis0 = (ankle0 - hip).normalized();
  const Vec3 pole = ((knee0 - hip) - (knee0 - hip).dot(axis0) * axis0).normalized();
  const double thigh = (knee0 - hip).norm(), shin = (ankle0 - knee0).norm();
  const double foot_to_toes = (leg.at(before, leg.toes) - ankle0).norm();
  // Forward, back, sideways, up (the knee bends more) and a twisted direction.
  for (const Vec3& move : {Vec3(0, 0, 0.1), Vec3(0, 0, -0.15), Vec3(0.12, 0, 0), Vec3(0, 0.2, 0),
                           Vec3(-0.08, 0.05, 0.1)}) {
    Pose pose = start;
    const Vec3 target = ankle0 + move;
    const Vec3 reached =
        solve_two_bone_ik(leg.skeleton, before, leg.chain, target, Vec3::UnitZ(), pose);
    const std::vector<Transform> after = forward_kinematics(leg.skeleton, pose);
    const Vec3 knee = leg.at(after, leg.chain.lower), ankle = leg.at(after, leg.chain.end);
    EXPECT_LE((ankle - target).norm(), kPositionTolerance) << move.transpose();
    EXPECT_LE((reached - ankle).norm(), kPositionTolerance);
    EXPECT_NEAR((knee - hip).norm(), thigh, kPositionTolerance);
    EXPECT_NEAR((ankle - knee).norm(), shin, kPositionTolerance);
    EXPECT_NEAR((leg.at(after, leg.toes) - ankle).norm(), foot_to_toes, kPositionTolerance);
    EXPECT_LE(
        angle_between_degrees(after[u(leg.chain.end)].rotation, before[u(leg.chain.end)].rotation),
        kAngleToleranceDegrees);
    // The knee lies in the plane of the hip-target line and the original pole, on the pole's side.
    const Vec3 normal = (target - hip).cross(pole).normalized();
    EXPECT_NEAR((knee - hip).dot(normal), 0.0, kPositionTolerance) << move.transpose();
    EXPECT_GT(knee_bend(leg, after, pole), 0.0) << move.transpose();
  }
}

TEST(TwoBoneIk, TheCurrentPositionLeavesThePoseAsItIs) {
  const Leg leg;
  const Pose start = crouch(leg, 25.0);
  const std::vector<Transform> before = forward_kinematics(leg.skeleton, start);
  Pose pose = start;
  solve_two_bone_ik(leg.skeleton, before, leg.chain, leg.at(before, leg.chain.end), Vec3::UnitZ(),
                    pose);
  for (const int j : {leg.chain.upper, leg.chain.lower, leg.chain.end})
    EXPECT_LE(angle_between_degrees(pose.rotations[u(j)], start.rotations[u(j)]),
              kAngleToleranceDegrees);
}

TEST(TwoBoneIk, OutOfReachStopsAtMaxReachWithoutNaN) {
  const Leg leg;
  const Pose start = crouch(leg, 20.0);
  const std::vector<Transform> before = forward_kinematics(leg.skeleton, start);
  const Vec3 hip = leg.at(before, leg.chain.upper);
  const double total = 0.84;  // 0.42 + 0.42
  const TwoBoneIkOptions options{.max_reach = 0.99};
  const Vec3 target = hip + Vec3(0.3, -2.0, 0.4);
  Pose pose = start;
  solve_two_bone_ik(leg.skeleton, before, leg.chain, target, Vec3::UnitZ(), pose, options);
  check_pose(leg.skeleton, pose, "solved pose");
  const std::vector<Transform> after = forward_kinematics(leg.skeleton, pose);
  const Vec3 ankle = leg.at(after, leg.chain.end);
  EXPECT_NEAR((ankle - hip).norm(), options.max_reach * total, kPositionTolerance);
  EXPECT_LE(((ankle - hip).normalized() - (target - hip).normalized()).norm(), kPositionTolerance);
  EXPECT_GT(knee_bend(leg, after, Vec3::UnitZ()), 0.0);
}

TEST(TwoBoneIk, AStraightChainBendsTowardsThePoleHint) {
  const Leg leg;
  const Pose start = leg.skeleton.rest_pose();  // legs straight down
  const std::vector<Transform> before = forward_kinematics(leg.skeleton, start);
  const Vec3 target = leg.at(before, leg.chain.end) + Vec3(0, 0.1, 0);
  for (const Vec3& hint : {Vec3(0, 0, 1), Vec3(1, 0, -0.2)}) {
    Pose pose = start;
    solve_two_bone_ik(leg.skeleton, before, leg.chain, target, hint, pose);
    const std::vector<Transform> after = forward_kinematics(leg.skeleton, pose);
    EXPECT_LE((leg.at(after, leg.chain.end) - target).norm(), kPositionTolerance);
    EXPECT_GT(knee_bend(leg, after, hint.normalized()), 0.0) << hint.transpose();
  }
  // Asked to stay where it is, the straight chain stays straight (no bend to max_reach).
  Pose pose = start;
  solve_two_bone_ik(leg.skeleton, before, leg.chain, leg.at(before, leg.chain.end), Vec3::UnitZ(),
                    pose);
  for (const int j : {leg.chain.upper, leg.chain.lower, leg.chain.end})
    EXPECT_LE(angle_between_degrees(pose.rotations[u(j)], Quat::Identity()),
              kAngleToleranceDegrees);
}

TEST(TwoBoneIk, BadChainsAndOptionsAreClearErrors) {
  const Leg leg;
  Pose pose = leg.skeleton.rest_pose();
  const std::vector<Transform> world = forward_kinematics(leg.skeleton, pose);
  const auto message = [&](const TwoBoneChain& chain,
                           const TwoBoneIkOptions& options) -> std::string {
    try {
      solve_two_bone_ik(leg.skeleton, world, chain, Vec3::Zero(), Vec3::UnitZ(), pose, options);
    } catch (const Error& e) {
      return e.what();
    }
    return "(no error)";
  };
  const TwoBoneChain skipped{leg.chain.upper, leg.chain.end, leg.bones.require(Bone::left_toes)};
  EXPECT_THAT(message(skipped, {}), HasSubstr("not a parent-child chain"));
  EXPECT_THAT(message({leg.chain.upper, leg.chain.lower, 1000}, {}), HasSubstr("outside"));
  for (const double reach : {0.0, 1.5, double{NAN}})
    EXPECT_THAT(message(leg.chain, {.max_reach = reach}), HasSubstr("max_reach"));
}

}  // namespace
}  // namespace orate::motion
