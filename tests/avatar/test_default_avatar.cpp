// The built-in avatar: size and structure, the skeleton and its weights, the 52 ARKit
// blendshapes (each moving its own region), lids that close, a jaw that opens, elbows and wrists
// that keep their volume, determinism and a GLB round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <optional>

#include "orate/avatar/default_avatar.hpp"
#include "orate/avatar/glb_writer.hpp"
#include "orate/avatar/posing.hpp"
#include "orate/face/arkit.hpp"
#include "orate/motion/default_skeleton.hpp"

namespace orate::avatar {
namespace {

const Avatar& built_in() {
  static const Avatar avatar = generate_default_avatar();
  return avatar;
}

const Mesh& mesh_named(const Avatar& avatar, std::string_view name) {
  for (const Mesh& mesh : avatar.meshes)
    if (mesh.name == name) return mesh;
  throw std::runtime_error("no mesh " + std::string(name));
}

Vec3 joint_position(const Avatar& avatar, std::string_view name) {
  return avatar.rest_world_transforms()[static_cast<std::size_t>(*avatar.find_node(name))].translation();
}

// The moved vertices of one target over a mesh: the largest move, and the centroid of the
// vertices weighted by how far they move.
struct Motion {
  float largest = 0.0f;
  Vec3 centroid = Vec3::Zero();
  Vec3 mean = Vec3::Zero();  // of the deltas, weighted the same way
};
Motion target_motion(const Mesh& mesh, std::string_view target) {
  const auto it = std::find(mesh.target_names.begin(), mesh.target_names.end(), target);
  EXPECT_NE(it, mesh.target_names.end()) << target;
  const auto t = static_cast<std::size_t>(it - mesh.target_names.begin());
  Motion motion;
  float total = 0.0f;
  for (const Primitive& p : mesh.primitives)
    for (std::size_t v = 0; v < p.vertex_count(); ++v) {
      const float d = p.targets[t].position_deltas[v].norm();
      motion.largest = std::max(motion.largest, d);
      motion.centroid += d * p.positions[v];
      motion.mean += d * p.targets[t].position_deltas[v];
      total += d;
    }
  if (total > 0.0f) {
    motion.centroid /= total;
    motion.mean /= total;
  }
  return motion;
}

// Ray (along -z from in front) against a mesh's triangles: the nearest hit's z, if any.
std::optional<float> hit_z(const std::vector<Vec3>& positions, const std::vector<std::uint32_t>& indices,
                           float x, float y) {
  std::optional<float> best;
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const Vec3& a = positions[indices[t]];
    const Vec3& b = positions[indices[t + 1]];
    const Vec3& c = positions[indices[t + 2]];
    // Barycentric coordinates of (x, y) in the triangle's projection onto the xy plane.
    const float det = (b.y() - c.y()) * (a.x() - c.x()) + (c.x() - b.x()) * (a.y() - c.y());
    if (std::abs(det) < 1e-12f) continue;
    const float l1 = ((b.y() - c.y()) * (x - c.x()) + (c.x() - b.x()) * (y - c.y())) / det;
    const float l2 = ((c.y() - a.y()) * (x - c.x()) + (a.x() - c.x()) * (y - c.y())) / det;
    const float l3 = 1.0f - l1 - l2;
    if (l1 < 0 || l2 < 0 || l3 < 0) continue;
    const float z = l1 * a.z() + l2 * b.z() + l3 * c.z();
    if (!best || z > *best) best = z;
  }
  return best;
}

// The avatar's vertices of one mesh after one frame, by primitive.
std::vector<PosedPrimitive> posed(const Avatar& avatar, const AvatarFrame& frame, std::string_view mesh) {
  std::vector<PosedMesh> out;
  pose_meshes(avatar, frame, out);
  for (std::size_t m = 0; m < avatar.meshes.size(); ++m)
    if (avatar.meshes[m].name == mesh) return out[m].primitives;
  return {};
}

AvatarFrame with_weights(const Avatar& avatar, const std::map<std::string, float>& weights) {
  AvatarFrame frame = rest_frame(avatar);
  for (std::size_t m = 0; m < avatar.meshes.size(); ++m)
    for (std::size_t t = 0; t < avatar.meshes[m].target_names.size(); ++t)
      if (auto it = weights.find(avatar.meshes[m].target_names[t]); it != weights.end())
        frame.weights[m][t] = it->second;
  return frame;
}

TEST(DefaultAvatar, IsAStylisedHumanoidOfTheRightSize) {
  const Avatar& avatar = built_in();
  EXPECT_GE(avatar.triangle_count(), 20000u);
  EXPECT_LE(avatar.triangle_count(), 60000u);
  const Bounds bounds = avatar.rest_bounds();
  EXPECT_NEAR(bounds.min.y(), 0.0f, 0.005f);   // the soles on the floor
  EXPECT_NEAR(bounds.max.y(), 1.72f, 0.02f);   // the top of the head
  ASSERT_EQ(avatar.materials.size(), 3u);
  EXPECT_EQ(avatar.materials[0].name, "skin");
  EXPECT_EQ(avatar.materials[1].name, "clothing");
  EXPECT_EQ(avatar.materials[2].name, "eyes");
  for (const Material& material : avatar.materials) {
    ASSERT_GE(material.base_color_texture, 0);
    const Texture& texture = avatar.textures[static_cast<std::size_t>(material.base_color_texture)];
    EXPECT_EQ(texture.rgba.size(), static_cast<std::size_t>(texture.width * texture.height * 4));
  }
  for (const Mesh& mesh : avatar.meshes)
    for (const Primitive& p : mesh.primitives) {
      EXPECT_EQ(p.normals.size(), p.vertex_count());
      EXPECT_EQ(p.uvs.size(), p.vertex_count());
      for (const Vec3& n : p.normals) ASSERT_NEAR(n.norm(), 1.0f, 1e-3f);
    }
}

TEST(DefaultAvatar, HasTheDefaultSkeletonWithFingersAndEyes) {
  const Avatar& avatar = built_in();
  const motion::Skeleton skeleton = motion::default_skeleton();
  ASSERT_EQ(avatar.skins.size(), 1u);
  EXPECT_EQ(avatar.skins[0].joints.size(), static_cast<std::size_t>(skeleton.size()));
  for (int j = 0; j < skeleton.size(); ++j)
    EXPECT_TRUE(avatar.find_node(skeleton.joint(j).name)) << skeleton.joint(j).name;
  EXPECT_TRUE(avatar.humanoid.missing_required().empty());
  EXPECT_GE(avatar.humanoid.left_eye, 0);
  EXPECT_GE(avatar.humanoid.right_eye, 0);
  // Every joint of every finger carries some of the hand's skin.
  const Mesh& body = mesh_named(avatar, "Body");
  std::map<int, float> carried;
  for (const Primitive& p : body.primitives)
    for (std::size_t v = 0; v < p.vertex_count(); ++v) {
      float sum = 0.0f;
      for (int k = 0; k < 4; ++k) {
        sum += p.weights[v][k];
        carried[avatar.skins[0].joints[p.joints[v][static_cast<std::size_t>(k)]]] += p.weights[v][k];
      }
      ASSERT_NEAR(sum, 1.0f, 1e-4f);
    }
  for (const std::string side : {"Left", "Right"})
    for (const std::string finger : {"Thumb", "Index", "Middle", "Ring", "Pinky"})
      for (int b = 1; b <= 3; ++b) {
        const std::string name = side + "Hand" + finger + std::to_string(b);
        EXPECT_GT(carried[*avatar.find_node(name)], 5.0f) << name;
      }
}

TEST(DefaultAvatar, Has52ArkitBlendshapesEachMovingItsRegion) {
  const Avatar& avatar = built_in();
  const Mesh& head = mesh_named(avatar, "Head");
  const Mesh& eyes = mesh_named(avatar, "Eyes");
  ASSERT_EQ(head.target_names.size(), static_cast<std::size_t>(face::kBlendShapeCount));
  ASSERT_EQ(eyes.target_names.size(), static_cast<std::size_t>(face::kBlendShapeCount));
  const Vec3 left_eye = joint_position(avatar, "LeftEye");
  const Vec3 right_eye = joint_position(avatar, "RightEye");
  const float eye_y = left_eye.y();
  for (int t = 0; t < face::kBlendShapeCount; ++t) {
    const std::string name(face::name(static_cast<face::BlendShape>(t)));
    EXPECT_EQ(head.target_names[static_cast<std::size_t>(t)], name);
    const bool gaze = name.starts_with("eyeLook");
    const Motion m = target_motion(gaze ? eyes : head, name);
    SCOPED_TRACE(name);
    // Visible: at least 2 mm somewhere (gaze: the eyeball turns).
    EXPECT_GT(m.largest, 0.002f);
    // One-sided shapes move their own side (the avatar's left is +x); the jaw and the mouth as a
    // whole move towards theirs.
    const bool sideways = name == "jawLeft" || name == "jawRight" || name == "mouthLeft" ||
                          name == "mouthRight";
    const float side = sideways ? m.mean.x() * 1e3f : m.centroid.x();
    if (name.ends_with("Left")) {
      EXPECT_GT(side, 0.004f);
    } else if (name.ends_with("Right")) {
      EXPECT_LT(side, -0.004f);
    }
    if (name.starts_with("eye")) {
      EXPECT_NEAR(m.centroid.y(), eye_y, 0.02f);
    } else if (name.starts_with("brow")) {
      EXPECT_GT(m.centroid.y(), eye_y + 0.005f);
    } else if (name.starts_with("cheek") || name.starts_with("nose")) {
      EXPECT_LT(m.centroid.y(), eye_y - 0.01f);
      EXPECT_GT(m.centroid.y(), eye_y - 0.07f);
    } else {  // jaw, mouth, tongue
      EXPECT_LT(m.centroid.y(), eye_y - 0.05f);
    }
  }
  // The eyeballs turn only with the gaze.
  for (const std::string name : {"eyeBlinkLeft", "jawOpen", "mouthSmileLeft", "browInnerUp"})
    EXPECT_EQ(target_motion(eyes, name).largest, 0.0f) << name;
  // Gaze directions: the left eye's "in" is towards the nose (-x), "up" is +y.
  const auto eyeball_front = [&](const std::string& target, const Vec3& eye) {
    const Primitive& p = eyes.primitives[0];
    const auto t = static_cast<std::size_t>(
        std::find(eyes.target_names.begin(), eyes.target_names.end(), target) - eyes.target_names.begin());
    std::optional<std::size_t> front;
    for (std::size_t v = 0; v < p.vertex_count(); ++v)
      if ((p.positions[v] - eye).norm() < 0.02f &&
          (!front || (p.positions[v] - eye).z() > (p.positions[*front] - eye).z()))
        front = v;
    return Vec3(p.positions[*front] + p.targets[t].position_deltas[*front] - eye);
  };
  EXPECT_LT(eyeball_front("eyeLookInLeft", left_eye).x(), -0.004f);
  EXPECT_GT(eyeball_front("eyeLookOutLeft", left_eye).x(), 0.004f);
  EXPECT_GT(eyeball_front("eyeLookInRight", right_eye).x(), 0.004f);
  EXPECT_GT(eyeball_front("eyeLookUpLeft", left_eye).y(), 0.004f);
  EXPECT_LT(eyeball_front("eyeLookDownRight", right_eye).y(), -0.004f);
}

TEST(DefaultAvatar, EyesShowAtRestAndTheLidsCloseFully) {
  const Avatar& avatar = built_in();
  for (const std::string side : {"Left", "Right"}) {
    SCOPED_TRACE(side);
    const Vec3 eye = joint_position(avatar, side + "Eye");
    const auto eyeball = posed(avatar, rest_frame(avatar), "Eyes")[0];
    const auto& eye_indices = mesh_named(avatar, "Eyes").primitives[0].indices;
    const auto& skin_indices = mesh_named(avatar, "Head").primitives[0].indices;
    const auto open = posed(avatar, rest_frame(avatar), "Head")[0];
    const auto closed = posed(avatar, with_weights(avatar, {{"eyeBlink" + side, 1.0f}}), "Head")[0];
    int seen_open = 0, seen_closed = 0, rays = 0;
    // Rays over the eye's opening, 1 mm apart, 20 mm wide and 12 mm tall.
    for (float dx = -0.010f; dx <= 0.0101f; dx += 0.001f)
      for (float dy = -0.006f; dy <= 0.0061f; dy += 0.001f) {
        const auto ball = hit_z(eyeball.positions, eye_indices, eye.x() + dx, eye.y() + dy);
        if (!ball) continue;
        ++rays;
        const auto lid_open = hit_z(open.positions, skin_indices, eye.x() + dx, eye.y() + dy);
        const auto lid_closed = hit_z(closed.positions, skin_indices, eye.x() + dx, eye.y() + dy);
        seen_open += !lid_open || *lid_open < *ball;
        seen_closed += !lid_closed || *lid_closed < *ball;
      }
    EXPECT_GT(rays, 100);
    EXPECT_GT(seen_open, 60) << "of " << rays;  // the eye is open at rest
    EXPECT_EQ(seen_closed, 0) << "of " << rays;  // and hidden when it blinks
  }
}

TEST(DefaultAvatar, JawOpensOntoTheTeethAndMouthCloseSealsTheLips) {
  const Avatar& avatar = built_in();
  const Vec3 eye = joint_position(avatar, "LeftEye");
  const auto& skin_indices = mesh_named(avatar, "Head").primitives[0].indices;
  const auto& mouth_indices = mesh_named(avatar, "Head").primitives[1].indices;
  // Along the middle of the face, the first surface a ray from the front meets at each height
  // from the nose to the chin: skin, or the mouth's inside (teeth, tongue, the inside).
  const auto inside_seen = [&](const std::map<std::string, float>& weights) {
    const auto head = posed(avatar, with_weights(avatar, weights), "Head");
    int inside = 0;
    for (float y = eye.y() - 0.095f; y <= eye.y() - 0.06f; y += 0.0005f) {
      const auto skin = hit_z(head[0].positions, skin_indices, 0.0f, y);
      const auto mouth = hit_z(head[1].positions, mouth_indices, 0.0f, y);
      inside += mouth && (!skin || *mouth > *skin);
    }
    return static_cast<float>(inside) * 0.5f;  // millimetres
  };
  EXPECT_LT(inside_seen({}), 0.6f);                                  // closed at rest
  EXPECT_GT(inside_seen({{"jawOpen", 1.0f}}), 12.0f);                // open onto teeth and tongue
  EXPECT_LT(inside_seen({{"jawOpen", 1.0f}, {"mouthClose", 1.0f}}), 3.0f);  // sealed again
}

// The jaw opens the mouth as a lens whose corners stay together: beyond the hole between the lips
// (about 13 mm either side of the middle) the lips move down as one, instead of the lower lip
// leaving the upper one with a wall of stretched skin between them.
TEST(DefaultAvatar, TheMouthOpensAsALensWithItsCornersTogether) {
  const Avatar& avatar = built_in();
  const float mouth_y = joint_position(avatar, "LeftEye").y() - 0.076f;  // the lips' parting line
  const auto rest = posed(avatar, rest_frame(avatar), "Head")[0];
  const auto open = posed(avatar, with_weights(avatar, {{"jawOpen", 1.0f}}), "Head")[0];
  for (const float side : {-1.0f, 1.0f}) {
    SCOPED_TRACE(side);
    float lowest = 0.0f, highest = -1.0f;
    int count = 0;
    for (std::size_t v = 0; v < rest.positions.size(); ++v) {
      const Vec3& p = rest.positions[v];
      if (side * p.x() < 0.016f || side * p.x() > 0.022f || std::abs(p.y() - mouth_y) > 0.003f ||
          p.z() < 0.095f)
        continue;
      const float dy = open.positions[v].y() - p.y();
      lowest = std::min(lowest, dy);
      highest = std::max(highest, dy);
      ++count;
    }
    EXPECT_GT(count, 10);
    EXPECT_LT(lowest, -0.002f);                 // the corners come down with the jaw
    // 4.5-5 mm here, from the corners' own shaping; 22 mm when the lower lip alone went down.
    EXPECT_LT(highest - lowest, 0.008f) << "the lips part by " << (highest - lowest) * 1000 << " mm";
  }
}

// The skin round a joint keeps its volume when it bends and twists: the mean distance of the
// skin near the joint from the joint, posed, against at rest.
TEST(DefaultAvatar, ElbowsAndWristsKeepTheirVolumeWhenTheyBendAndTwist) {
  const Avatar& avatar = built_in();
  const auto rest_world = avatar.rest_world_transforms();
  AvatarFrame frame = rest_frame(avatar);
  const int forearm = *avatar.find_node("LeftForeArm"), hand = *avatar.find_node("LeftHand");
  const Vec3 along = (rest_world[static_cast<std::size_t>(hand)].translation() -
                      rest_world[static_cast<std::size_t>(forearm)].translation()).normalized();
  // Bend the elbow 110 degrees forwards and turn the hand 90 degrees about the forearm; the
  // rotations are in each joint's parent frame, the rest frames being the A-pose's.
  const Eigen::Matrix3f arm_frame = rest_world[static_cast<std::size_t>(forearm)].linear();
  const Vec3 hinge = along.cross(Vec3::UnitZ()).normalized();
  Quat& elbow = frame.nodes[static_cast<std::size_t>(forearm)].rotation;
  elbow = Quat(Eigen::AngleAxisf(1.92f, Vec3(arm_frame.transpose() * hinge))) * elbow;
  Quat& wrist = frame.nodes[static_cast<std::size_t>(hand)].rotation;
  wrist = Quat(Eigen::AngleAxisf(std::numbers::pi_v<float> / 2, Vec3(arm_frame.transpose() * along))) * wrist;
  frame.world = world_transforms(frame.nodes);
  const auto body = posed(avatar, frame, "Body");
  const Mesh& mesh = mesh_named(avatar, "Body");
  for (const int joint : {forearm, hand}) {
    SCOPED_TRACE(avatar.nodes[static_cast<std::size_t>(joint)].name);
    const Vec3 rest_at = rest_world[static_cast<std::size_t>(joint)].translation();
    const Vec3 posed_at = frame.world[static_cast<std::size_t>(joint)].translation();
    double rest_sum = 0, posed_sum = 0;
    int count = 0;
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p)
      for (std::size_t v = 0; v < mesh.primitives[p].vertex_count(); ++v) {
        const Vec3& r = mesh.primitives[p].positions[v];
        if ((r - rest_at).norm() > 0.06f || std::abs((r - rest_at).dot(along)) > 0.015f) continue;
        rest_sum += (r - rest_at).norm();
        posed_sum += (body[p].positions[v] - posed_at).norm();
        ++count;
      }
    ASSERT_GT(count, 20);
    EXPECT_GT(posed_sum / rest_sum, 0.7);
  }
}

TEST(DefaultAvatar, IsDeterministicAndRoundTripsThroughGlb) {
  const Avatar again = generate_default_avatar();
  const Avatar& avatar = built_in();
  ASSERT_EQ(again.meshes.size(), avatar.meshes.size());
  for (std::size_t m = 0; m < avatar.meshes.size(); ++m)
    for (std::size_t p = 0; p < avatar.meshes[m].primitives.size(); ++p) {
      const auto& a = avatar.meshes[m].primitives[p];
      const auto& b = again.meshes[m].primitives[p];
      ASSERT_EQ(a.positions.size(), b.positions.size());
      for (std::size_t v = 0; v < a.positions.size(); ++v) ASSERT_EQ(a.positions[v], b.positions[v]);
      ASSERT_EQ(a.indices, b.indices);
    }
  const std::vector<std::uint8_t> glb = avatar_glb_bytes(avatar);
  const Avatar loaded = load_avatar_from_memory(glb, "default.glb");
  EXPECT_EQ(loaded.vertex_count(), avatar.vertex_count());
  EXPECT_EQ(loaded.triangle_count(), avatar.triangle_count());
  EXPECT_EQ(loaded.morph_target_names(), avatar.morph_target_names());
  EXPECT_TRUE(loaded.humanoid.missing_required().empty());
  EXPECT_GE(loaded.humanoid.left_eye, 0);
  EXPECT_GE(loaded.humanoid.right_eye, 0);
}

}  // namespace
}  // namespace orate::avatar
