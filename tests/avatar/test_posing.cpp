// Posing the hand-built skinned triangle: node tracks, morph weights, skinning, rigid meshes.
#include <gtest/gtest.h>

#include <numbers>

#include "glb_builder.hpp"
#include "orate/avatar/posing.hpp"
#include "test_data.hpp"

namespace orate::avatar {
namespace {

constexpr float kExact = 1e-5f;

Avatar load(const test::GlbBuilder& glb) {
  const auto bytes = glb.bytes();
  return load_avatar_from_memory(bytes, "triangle.glb");
}

TEST(Posing, RestFrameKeepsTheBindPose) {
  const Avatar avatar = load(test::skinned_triangle());
  std::vector<PosedMesh> posed;
  pose_meshes(avatar, rest_frame(avatar), posed);
  ASSERT_EQ(posed.size(), 1u);
  const auto& p = posed[0].primitives[0];
  for (std::size_t v = 0; v < 3; ++v)
    EXPECT_LT((p.positions[v] - avatar.meshes[0].primitives[0].positions[v]).norm(), kExact);
  EXPECT_LT((p.normals[0] - Vec3::UnitZ()).norm(), kExact);
}

TEST(Posing, TracksMoveTheSkinAndMorphTargetsAddBeforeSkinning) {
  const Avatar avatar = load(test::skinned_triangle());
  AvatarAnimation animation;
  animation.frames = 2;
  // Frame 1: the hips (joint of every vertex, at y = 1) turn 90 degrees about Z and move 0.5 in
  // X; target 0 ("jawOpen", vertex 0 up by 0.1) at weight 1.
  NodeTrack hips;
  hips.node = 1;
  hips.rotations = {Quat::Identity(), Quat(Eigen::AngleAxisf(std::numbers::pi_v<float> / 2, Vec3::UnitZ()))};
  hips.translations = {Vec3(0, 1, 0), Vec3(0.5f, 1, 0)};
  animation.nodes.push_back(hips);
  animation.weights.push_back({3, 2, {0, 0, 1, 0}});
  std::vector<PosedMesh> posed;
  pose_meshes(avatar, frame_of(avatar, animation, 1), posed);
  const auto& p = posed[0].primitives[0];
  // Vertex 0 (0, 0, 0) + (0, 0.1, 0), 0.9 below the hips: turned onto +X of the hips, at (1.4, 1).
  EXPECT_LT((p.positions[0] - Vec3(1.4f, 1.0f, 0.0f)).norm(), kExact);
  // Vertex 1 (1, 0, 0): (1, -1) from the hips, turned: (1, 1) from them.
  EXPECT_LT((p.positions[1] - Vec3(1.5f, 2.0f, 0.0f)).norm(), kExact);
  EXPECT_LT((p.normals[1] - Vec3::UnitZ()).norm(), kExact);  // the turn is about the normal
  // Frame 0: the rest pose again (and frames past the end clamp to the last one).
  pose_meshes(avatar, frame_of(avatar, animation, 0), posed);
  EXPECT_LT((posed[0].primitives[0].positions[1] - Vec3(1, 0, 0)).norm(), kExact);
  pose_meshes(avatar, frame_of(avatar, animation, 9), posed);
  EXPECT_LT((posed[0].primitives[0].positions[1] - Vec3(1.5f, 2.0f, 0.0f)).norm(), kExact);
  // A track naming a node the avatar lacks.
  animation.nodes[0].node = 99;
  EXPECT_NE(orate::test::error_of([&] { frame_of(avatar, animation, 0); }).find("names node 99"),
            std::string::npos);
}

TEST(Posing, RigidMeshFollowsItsNode) {
  const Avatar avatar = load(test::skinned_triangle({}, false));
  AvatarAnimation animation;
  animation.frames = 1;
  animation.nodes.push_back({3, {}, {Vec3(0, 0, 2)}});  // the mesh node moves 2 forward
  std::vector<PosedMesh> posed;
  pose_meshes(avatar, frame_of(avatar, animation, 0), posed);
  EXPECT_LT((posed[0].primitives[0].positions[2] - Vec3(0, 1, 2)).norm(), kExact);
}

}  // namespace
}  // namespace orate::avatar
