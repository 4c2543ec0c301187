// Pieces of the generated avatar shared by its body and head (not public); see default_avatar.hpp.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <functional>
#include <string_view>
#include <vector>

#include "orate/motion/skeleton.hpp"
#include "sculpt.hpp"

namespace orate::avatar::generator {

using Vec2 = Eigen::Vector2f;
using Vec4 = Eigen::Vector4f;

// The default skeleton in the avatar's rest pose: the skeleton's T-pose with the upper arms
// lowered to an A-pose (kArmDrop), so the shoulders deform least in the poses speech uses.
struct Rig {
  motion::Skeleton skeleton;
  std::vector<Eigen::Quaternionf> rest;  // per joint, its rotation relative to its parent
  std::vector<Eigen::Affine3f> frame;    // per joint, its world transform
  std::vector<Vec3> world;               // per joint, its world position
  explicit Rig(motion::Skeleton s);
  int joint(std::string_view name) const;
  Vec3 at(std::string_view name) const { return world[static_cast<std::size_t>(joint(name))]; }
  // A point given in a joint's own frame (as the T-posed skeleton's offsets are), in the world.
  Vec3 point(int joint, const Vec3& local) const {
    return frame[static_cast<std::size_t>(joint)] * local;
  }
  Eigen::Quaternionf turn(int joint) const {
    return Eigen::Quaternionf(frame[static_cast<std::size_t>(joint)].linear());
  }
};
inline constexpr float kArmDrop = 0.75f;  // radians below horizontal

// What a sculpt primitive's tag binds to: joint weights as a function of the position.
class Bindings {
 public:
  using Weights = std::vector<float>;  // one per joint
  // Rigidly to one joint.
  int bone(int joint);
  // From joint `a` to joint `b` along the segment pa -> pb: all `a` before `from` (a fraction of
  // the segment), all `b` after `to`, smooth between.
  int blend(int a, const Vec3& pa, int b, const Vec3& pb, float from, float to);
  // Any function.
  int custom(std::function<void(const Vec3&, Weights&, float)> binding);
  void apply(int tag, const Vec3& p, Weights& weights, float scale) const;

 private:
  std::vector<std::function<void(const Vec3&, Weights&, float)>> list_;
};

struct Skinning {
  std::vector<std::array<std::uint16_t, 4>> joints;
  std::vector<Vec4> weights;
};

// Skin weights of a sculpt's mesh: each vertex takes the bindings of the primitives it lies near
// (weighted by exp(-distance / falloff)), smoothed over the mesh `smoothing` times, the four
// largest kept and normalised.
Skinning skin_weights(const Sculpt& sculpt, const Bindings& bindings, const RawMesh& mesh,
                      int joint_count, float falloff, int smoothing);
// Every vertex bound rigidly to one joint.
Skinning rigid_skinning(std::size_t vertices, int joint);

// One surface of the avatar, ready to become (part of) a glTF primitive.
struct Part {
  RawMesh mesh;
  std::vector<Vec2> uvs;
  Skinning skin;
  // Morph target deltas: empty, or one list of position deltas per target (per vertex).
  std::vector<std::vector<Vec3>> targets;
};

// Appends b to a (vertices, triangles, skin, uvs and targets; both must have the same number of
// targets, or b none).
void append(Part& a, const Part& b);

// Material slots of the generated avatar.
enum Material : int { kSkin = 0, kClothing = 1, kEyes = 2 };

// UV squares of the atlases (centres in [0, 1]^2).
namespace atlas {
// Clothing: flat blocks, three across and two down.
inline const Vec2 kShirt{1.0f / 6.0f, 0.25f};
inline const Vec2 kTrousers{0.5f, 0.25f};
inline const Vec2 kShoes{5.0f / 6.0f, 0.25f};
inline const Vec2 kSole{1.0f / 6.0f, 0.75f};
inline const Vec2 kHair{0.5f, 0.75f};
// Eyes: the iris disc of the front hemisphere in [0, 0.5]^2; flat blocks elsewhere.
inline const Vec2 kIrisCentre{0.25f, 0.25f};
inline constexpr float kIrisRadius = 0.25f;  // UV radius of the hemisphere's rim
inline const Vec2 kTeeth{0.75f, 0.25f};
inline const Vec2 kTongue{0.25f, 0.75f};
inline const Vec2 kGums{0.75f, 0.75f};  // the inside of the mouth
}  // namespace atlas

struct BodyParts {
  Part clothing;  // shirt, trousers, shoes, and the hair
  Part hands;     // skin
};
BodyParts make_body(const Rig& rig);

// The skin texture's paint, kSkinPaintSize squared: per texel, x how much lip (and inside of the
// mouth) and y how much brow (and lash line) colour covers the skin.
inline constexpr int kSkinPaintSize = 1024;
// Where the hands sample the skin texture: plain skin.
inline const Vec2 kPlainSkin{0.02f, 0.98f};

struct HeadParts {
  Part skin;    // head and neck, its texture coordinates into the painted skin; 52 targets
  std::vector<Vec2> skin_paint;
  Part mouth;   // teeth and tongue (eye atlas); 52 targets
  Part eyes;    // both eyeballs (eye atlas); 52 targets, only the gaze ones move
};
HeadParts make_head(const Rig& rig);
Part make_hair(const Rig& rig);

}  // namespace orate::avatar::generator
