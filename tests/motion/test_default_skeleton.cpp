#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "orate/core/error.hpp"
#include "orate/motion/bone_map.hpp"
#include "orate/motion/bvh.hpp"
#include "orate/motion/default_skeleton.hpp"

namespace orate::motion {
namespace {

// World positions at rest, and the world position of each end site.
struct Rest {
  std::vector<Transform> world;
  Vec3 at(const Skeleton& s, const char* name) const {
    return world[static_cast<std::size_t>(s.index_of(name))].position;
  }
  Vec3 tip(const Skeleton& s, const char* name) const {
    const int j = s.index_of(name);
    return world[static_cast<std::size_t>(j)].apply(*s.joint(j).end_site);
  }
};
Rest rest_of(const Skeleton& s) { return {forward_kinematics(s, s.rest_pose())}; }

TEST(DefaultSkeleton, MapsEveryHumanoidBoneByName) {
  const Skeleton s = default_skeleton();
  const BoneMap bones = map_bones(s);
  ASSERT_TRUE(bones.rig.has_value());
  EXPECT_EQ(*bones.rig, Rig::mixamo);
  EXPECT_EQ(bones.mapped_count(), kBoneCount);
  EXPECT_EQ(s.joint(bones.require(Bone::upper_chest)).name, "Spine2");
  EXPECT_EQ(s.joint(bones.require(Bone::right_little_distal)).name, "RightHandPinky3");
  EXPECT_TRUE(s.find("LeftEye") && s.find("RightEye"));
}

TEST(DefaultSkeleton, StandsOnTheFloorAtItsHeightFacingPlusZ) {
  for (double height : {1.0, 1.72, 2.5}) {
    const Skeleton s = default_skeleton(height);
    const Rest r = rest_of(s);
    EXPECT_NEAR(r.tip(s, "Head").y(), height, 1e-9) << height;
    // The soles on the floor: the toes' end sites at 0, every joint above it.
    EXPECT_NEAR(r.tip(s, "LeftToeBase").y(), 0.0, 1e-9);
    for (const Transform& t : r.world) EXPECT_GT(t.position.y(), -1e-9);
    // Toes and eyes point to the front (+Z).
    EXPECT_GT(r.tip(s, "LeftToeBase").z(), r.at(s, "LeftFoot").z() + 0.1 * height);
    EXPECT_GT(r.at(s, "LeftEye").z(), r.at(s, "Head").z());
  }
  EXPECT_THROW(default_skeleton(0.5), Error);
  EXPECT_THROW(default_skeleton(std::nan("")), Error);
}

TEST(DefaultSkeleton, HasHumanProportionsInATPose) {
  const Skeleton s = default_skeleton(1.72);
  const Rest r = rest_of(s);
  // The left side is +X (the subject faces +Z, so their right is -X).
  EXPECT_GT(r.at(s, "LeftHand").x(), 0.5);
  // T-pose: shoulder, elbow and wrist level.
  EXPECT_NEAR(r.at(s, "LeftForeArm").y(), r.at(s, "LeftArm").y(), 1e-9);
  EXPECT_NEAR(r.at(s, "LeftHand").y(), r.at(s, "LeftArm").y(), 1e-9);
  // Arm span (middle finger tip to tip) about the height.
  const double span = r.tip(s, "LeftHandMiddle3").x() - r.tip(s, "RightHandMiddle3").x();
  EXPECT_NEAR(span, 1.72, 0.05);
  // Legs about half the height, the head about 1/7.5 of it (chin below the head joint).
  EXPECT_NEAR(r.at(s, "LeftUpLeg").y() / 1.72, 0.52, 0.03);
  EXPECT_NEAR((r.tip(s, "Head").y() - r.at(s, "Neck").y()) / 1.72, 0.16, 0.03);
  // Mirror symmetry: every Left joint has a Right twin at (-x, y, z).
  int pairs = 0;
  for (int j = 0; j < s.size(); ++j) {
    const std::string& name = s.joint(j).name;
    if (name.rfind("Left", 0) != 0) continue;
    const int twin = s.index_of("Right" + name.substr(4));
    const Vec3 a = r.world[static_cast<std::size_t>(j)].position;
    const Vec3 b = r.world[static_cast<std::size_t>(twin)].position;
    EXPECT_NEAR(a.x(), -b.x(), 1e-9) << name;
    EXPECT_NEAR(a.y(), b.y(), 1e-9) << name;
    EXPECT_NEAR(a.z(), b.z(), 1e-9) << name;
    ++pairs;
  }
  EXPECT_EQ(pairs, 1 + 4 + 15 + 4);  // eye; shoulder to hand; 5 fingers x 3; leg to toes
  // Fingers: three joints each, the thumb in front of the index, the index in front of the pinky.
  EXPECT_GT(r.at(s, "LeftHandThumb2").z(), r.at(s, "LeftHandIndex1").z());
  EXPECT_GT(r.at(s, "LeftHandIndex1").z(), r.at(s, "LeftHandPinky1").z());
}

TEST(DefaultSkeleton, RoundTripsThroughBvh) {
  Clip clip;
  clip.skeleton = default_skeleton();
  clip.frames.push_back(clip.skeleton.rest_pose());
  const Clip back = parse_bvh(format_bvh(clip), "default.bvh");
  ASSERT_EQ(back.skeleton.size(), clip.skeleton.size());
  for (int j = 0; j < clip.skeleton.size(); ++j) {
    EXPECT_EQ(back.skeleton.joint(j).name, clip.skeleton.joint(j).name);
    EXPECT_LT((back.skeleton.joint(j).offset - clip.skeleton.joint(j).offset).norm(), 1e-5);
  }
}

}  // namespace
}  // namespace orate::motion
