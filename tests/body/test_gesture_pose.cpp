#include <gtest/gtest.h>

#include "orate/body/gesture_pose.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/default_skeleton.hpp"

namespace orate::body {
namespace {

using motion::Bone;
using motion::Vec3;

struct Rig {
  motion::Skeleton skeleton = motion::default_skeleton();
  motion::BoneMap bones = motion::map_bones(skeleton);
  GestureSpace space{skeleton, bones};
  std::vector<motion::Transform> world(const motion::Pose& pose) const {
    return motion::forward_kinematics(skeleton, pose);
  }
  Vec3 at(const std::vector<motion::Transform>& w, Bone bone) const {
    return w[static_cast<std::size_t>(bones.require(bone))].position;
  }
};

// Palm normal of a posed hand from its knuckles: out of the palm (fingers x thumb side on the
// left, thumb side x fingers on the right), as at rest where the palms face down.
Vec3 palm_normal(const Rig& rig, const std::vector<motion::Transform>& w, Side side) {
  const bool left = side == Side::left;
  const Vec3 wrist = rig.at(w, left ? Bone::left_hand : Bone::right_hand);
  const Vec3 fingers = (rig.at(w, left ? Bone::left_middle_proximal : Bone::right_middle_proximal) - wrist).normalized();
  Vec3 thumb_side = rig.at(w, left ? Bone::left_index_proximal : Bone::right_index_proximal) -
                    rig.at(w, left ? Bone::left_little_proximal : Bone::right_little_proximal);
  thumb_side = (thumb_side - thumb_side.dot(fingers) * fingers).normalized();
  return left ? fingers.cross(thumb_side) : thumb_side.cross(fingers);
}

TEST(GestureSpace, LevelsRunLowToHighCentreToPeripheryCloseToFar) {
  const Rig rig;
  double last = -1e9;
  for (Height h : {Height::low, Height::belly, Height::chest, Height::shoulder, Height::face, Height::high}) {
    const double y = rig.space.wrist_position(Side::right, {h, Lateral::near, Depth::near}).y();
    EXPECT_GT(y, last);
    last = y;
  }
  last = -1e9;
  for (Lateral l : {Lateral::across, Lateral::centre, Lateral::near, Lateral::side, Lateral::periphery}) {
    // The left hand's outward is +X; the right hand's mirrors it.
    const Vec3 left = rig.space.wrist_position(Side::left, {Height::chest, l, Depth::near});
    const Vec3 right = rig.space.wrist_position(Side::right, {Height::chest, l, Depth::near});
    EXPECT_GT(left.x(), last);
    EXPECT_DOUBLE_EQ(left.x(), -right.x());
    last = left.x();
  }
  last = -1e9;
  for (Depth d : {Depth::close, Depth::near, Depth::far}) {
    const double z = rig.space.wrist_position(Side::left, {Height::chest, Lateral::near, d}).z();
    EXPECT_GT(z, last);
    last = z;
  }
  // Across the midline means the other side.
  EXPECT_LT(rig.space.wrist_position(Side::left, {Height::chest, Lateral::across, Depth::near}).x(), 0.0);
}

TEST(PoseArm, ReachesTheTargetWithTheElbowDownAndBonesKept) {
  const Rig rig;
  const auto rest = rig.world(rig.skeleton.rest_pose());
  const double upper = (rig.at(rest, Bone::right_lower_arm) - rig.at(rest, Bone::right_upper_arm)).norm();
  for (Side side : {Side::left, Side::right})
    for (Height h : {Height::belly, Height::chest, Height::face})
      for (Lateral l : {Lateral::across, Lateral::centre, Lateral::side})
        for (Depth d : {Depth::close, Depth::near}) {
          motion::Pose pose = rig.skeleton.rest_pose();
          const WristTarget target{h, l, d};
          const Vec3 reached = pose_arm(rig.space, side, {target, Palm::inward, HandShape::open}, pose);
          const auto w = rig.world(pose);
          const Bone hand = side == Side::left ? Bone::left_hand : Bone::right_hand;
          const Bone elbow = side == Side::left ? Bone::left_lower_arm : Bone::right_lower_arm;
          const Bone shoulder = side == Side::left ? Bone::left_upper_arm : Bone::right_upper_arm;
          EXPECT_LT((rig.at(w, hand) - rig.space.wrist_position(side, target)).norm(), 1e-6);
          EXPECT_LT((rig.at(w, hand) - reached).norm(), 1e-9);
          EXPECT_NEAR((rig.at(w, elbow) - rig.at(w, shoulder)).norm(), upper, 1e-9);
          // The elbow hangs below the shoulder-wrist line, never up into a chicken wing.
          const Vec3 s = rig.at(w, shoulder), e = rig.at(w, elbow), x = rig.at(w, hand);
          const double along = (e - s).dot((x - s).normalized());
          const Vec3 off_line = (e - s) - along * (x - s).normalized();
          EXPECT_LT(off_line.y(), 0.0);
        }
}

TEST(PoseArm, TurnsThePalmToFaceTheNamedWay) {
  const Rig rig;
  struct Case {
    Palm palm;
    Vec3 left, right;  // where each palm must face
  };
  const Case cases[] = {{Palm::up, Vec3::UnitY(), Vec3::UnitY()},
                        {Palm::down, -Vec3::UnitY(), -Vec3::UnitY()},
                        {Palm::forward, Vec3::UnitZ(), Vec3::UnitZ()},
                        {Palm::inward, -Vec3::UnitX(), Vec3::UnitX()},
                        {Palm::outward, Vec3::UnitX(), -Vec3::UnitX()},
                        {Palm::body, -Vec3::UnitZ(), -Vec3::UnitZ()}};
  for (const Case& c : cases)
    for (Side side : {Side::left, Side::right}) {
      motion::Pose pose = rig.skeleton.rest_pose();
      pose_arm(rig.space, side, {{Height::chest, Lateral::near, Depth::near}, c.palm, HandShape::open}, pose);
      const Vec3 n = palm_normal(rig, rig.world(pose), side);
      EXPECT_GT(n.dot(side == Side::left ? c.left : c.right), 0.95)
          << "palm " << static_cast<int>(c.palm) << " side " << static_cast<int>(side) << ": "
          << n.transpose();
    }
}

TEST(PoseArm, PointsTheFingersWhereAsked) {
  const Rig rig;
  struct Case {
    Towards towards;
    Vec3 left;  // for the left hand; the right mirrors X
  };
  const Case cases[] = {{Towards::out, Vec3::UnitX()}, {Towards::in, -Vec3::UnitX()},
                        {Towards::up, Vec3::UnitY()}, {Towards::down, -Vec3::UnitY()},
                        {Towards::forward, Vec3::UnitZ()}, {Towards::back, -Vec3::UnitZ()}};
  for (const Case& c : cases)
    for (Side side : {Side::left, Side::right}) {
      motion::Pose pose = rig.skeleton.rest_pose();
      pose_arm(rig.space, side, {{Height::shoulder, Lateral::side, Depth::near}, Palm::down, HandShape::point, c.towards}, pose);
      const auto w = rig.world(pose);
      const bool left = side == Side::left;
      const Vec3 along = (rig.at(w, left ? Bone::left_index_distal : Bone::right_index_distal) -
                          rig.at(w, left ? Bone::left_index_proximal : Bone::right_index_proximal)).normalized();
      const Vec3 want = left ? c.left : Vec3(-c.left.x(), c.left.y(), c.left.z());
      EXPECT_GT(along.dot(want), 0.9) << static_cast<int>(c.towards) << " " << along.transpose();
    }
  EXPECT_EQ(towards_named("back"), Towards::back);
  EXPECT_FALSE(towards_named("sideways"));
}

TEST(PoseFingers, ShapesCurlTheRightFingers) {
  const Rig rig;
  // Tip distance from the wrist, relative to the straight finger's.
  auto reach = [&](const motion::Pose& pose, Bone proximal, Bone distal) {
    const auto w = rig.world(pose);
    const auto rest = rig.world(rig.skeleton.rest_pose());
    auto tip = [&](const std::vector<motion::Transform>& t) {
      const int j = rig.bones.require(distal);
      return t[static_cast<std::size_t>(j)].apply(*rig.skeleton.joint(j).end_site);
    };
    const Vec3 base_now = rig.at(w, proximal), base_rest = rig.at(rest, proximal);
    return (tip(w) - base_now).norm() / (tip(rest) - base_rest).norm();
  };
  auto shaped = [&](HandShape shape) {
    motion::Pose pose = rig.skeleton.rest_pose();
    pose_fingers(rig.space, Side::right, shape, pose);
    return pose;
  };
  const auto fist = shaped(HandShape::fist), point = shaped(HandShape::point),
             open = shaped(HandShape::open), two = shaped(HandShape::two);
  EXPECT_LT(reach(fist, Bone::right_index_proximal, Bone::right_index_distal), 0.6);
  EXPECT_LT(reach(fist, Bone::right_little_proximal, Bone::right_little_distal), 0.6);
  EXPECT_GT(reach(point, Bone::right_index_proximal, Bone::right_index_distal), 0.99);
  EXPECT_LT(reach(point, Bone::right_middle_proximal, Bone::right_middle_distal), 0.6);
  EXPECT_GT(reach(two, Bone::right_middle_proximal, Bone::right_middle_distal), 0.99);
  EXPECT_LT(reach(two, Bone::right_ring_proximal, Bone::right_ring_distal), 0.6);
  for (Bone b : {Bone::right_index_proximal, Bone::right_little_proximal})
    EXPECT_GT(reach(open, b, b == Bone::right_index_proximal ? Bone::right_index_distal : Bone::right_little_distal), 0.97);
  // A fist curls towards the palm (down at rest), not away from it.
  const auto w = rig.world(fist);
  const int tip_joint = rig.bones.require(Bone::right_middle_distal);
  const Vec3 tip = w[static_cast<std::size_t>(tip_joint)].apply(*rig.skeleton.joint(tip_joint).end_site);
  EXPECT_LT(tip.y(), rig.at(w, Bone::right_hand).y());
  // The thumb of a fist crosses in front of the palm's side: it moves down and inwards.
  const auto rest = rig.world(rig.skeleton.rest_pose());
  EXPECT_LT(rig.at(w, Bone::right_thumb_distal).y(), rig.at(rest, Bone::right_thumb_distal).y());
}

TEST(PoseArm, LeftAndRightMirror) {
  const Rig rig;
  motion::Pose pose = rig.skeleton.rest_pose();
  const HandPose hand{{Height::chest, Lateral::side, Depth::near}, Palm::up, HandShape::point};
  pose_arm(rig.space, Side::left, hand, pose);
  pose_arm(rig.space, Side::right, hand, pose);
  const auto w = rig.world(pose);
  for (auto [l, r] : {std::pair{Bone::left_lower_arm, Bone::right_lower_arm},
                      std::pair{Bone::left_hand, Bone::right_hand},
                      std::pair{Bone::left_index_distal, Bone::right_index_distal},
                      std::pair{Bone::left_thumb_distal, Bone::right_thumb_distal}}) {
    const Vec3 a = rig.at(w, l), b = rig.at(w, r);
    EXPECT_NEAR(a.x(), -b.x(), 1e-6);
    EXPECT_NEAR(a.y(), b.y(), 1e-6);
    EXPECT_NEAR(a.z(), b.z(), 1e-6);
  }
}

TEST(GesturePose, NamesRoundTripAndUnknownOnesAreRefused) {
  EXPECT_EQ(height_named("face"), Height::face);
  EXPECT_EQ(lateral_named("periphery"), Lateral::periphery);
  EXPECT_EQ(depth_named("far"), Depth::far);
  EXPECT_EQ(palm_named("forward"), Palm::forward);
  EXPECT_EQ(hand_shape_named("thumbs_up"), HandShape::thumbs_up);
  EXPECT_FALSE(height_named("Face"));
  EXPECT_FALSE(hand_shape_named("claw"));
}

TEST(GestureSpace, NeedsArms) {
  motion::Skeleton s;
  s.add_joint({.name = "Hips", .channels = motion::default_root_channels()});
  const motion::BoneMap bones = motion::map_bones(s, motion::Rig::mixamo);
  EXPECT_THROW(GestureSpace(s, bones), Error);
}

}  // namespace
}  // namespace orate::body
