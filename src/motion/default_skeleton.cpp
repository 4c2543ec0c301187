// orate's humanoid skeleton; see default_skeleton.hpp.
#include "orate/motion/default_skeleton.hpp"

#include <array>
#include <string>

#include "orate/core/error.hpp"

namespace orate::motion {
namespace {

// The proportions, in metres for a 1.72 m adult (scaled for other heights). The soles are at
// y = 0; the hips joint (the root) sits above the midpoint of the hip joints.
constexpr double kReferenceHeight = 1.72;
constexpr double kHipsHeight = 0.96;

struct Finger {
  const char* name;
  Vec3 base;                     // knuckle from the wrist (left hand)
  std::array<double, 3> bones;   // proximal, intermediate, distal lengths
  double tip;                    // end site past the last joint
};

// Left hand, palm down, fingers along +X, the index towards the front (+Z).
const std::array<Finger, 4> kFingers = {{
    {"Index", {0.092, 0.004, 0.026}, {0.040, 0.024, 0.020}, 0.020},
    {"Middle", {0.095, 0.004, 0.006}, {0.044, 0.028, 0.022}, 0.021},
    {"Ring", {0.090, 0.002, -0.013}, {0.041, 0.026, 0.021}, 0.020},
    {"Pinky", {0.082, -0.001, -0.030}, {0.032, 0.019, 0.018}, 0.018},
}};

}  // namespace

Skeleton default_skeleton(double height) {
  if (!(height >= 1.0 && height <= 2.5))
    fail("default skeleton: height {} m is outside [1.0, 2.5]", height);
  const double k = height / kReferenceHeight;
  Skeleton s;
  auto add = [&](const std::string& name, int parent, Vec3 offset) {
    Joint joint;
    joint.name = name;
    joint.parent = parent;
    joint.offset = offset * k;
    if (parent < 0) joint.channels = default_root_channels();
    return s.add_joint(std::move(joint));
  };
  auto end_site = [&](int joint, Vec3 offset) { s.set_end_site(joint, Vec3(offset * k)); };

  const int hips = add("Hips", -1, {0.0, kHipsHeight, 0.0});
  const int spine = add("Spine", hips, {0.0, 0.09, 0.005});
  const int spine1 = add("Spine1", spine, {0.0, 0.11, 0.0});
  const int spine2 = add("Spine2", spine1, {0.0, 0.12, -0.005});
  const int neck = add("Neck", spine2, {0.0, 0.16, -0.01});
  const int head = add("Head", neck, {0.0, 0.09, 0.015});
  end_site(head, {0.0, 0.19, 0.0});
  for (const double side : {1.0, -1.0}) {
    const std::string name = side > 0 ? "Left" : "Right";
    const int eye = add(name + "Eye", head, {side * 0.032, 0.075, 0.085});
    end_site(eye, {0.0, 0.0, 0.02});
  }
  for (const double side : {1.0, -1.0}) {
    const std::string name = side > 0 ? "Left" : "Right";
    const int shoulder = add(name + "Shoulder", spine2, {side * 0.03, 0.12, 0.0});
    const int arm = add(name + "Arm", shoulder, {side * 0.12, 0.0, -0.01});
    const int forearm = add(name + "ForeArm", arm, {side * 0.28, 0.0, 0.0});
    const int hand = add(name + "Hand", forearm, {side * 0.25, 0.0, 0.0});
    // The thumb leaves the wrist forwards and a little down, then points along the diagonal.
    const Vec3 thumb_direction = Vec3(side * 0.62, -0.2, 0.76).normalized();
    int thumb = add(name + "HandThumb1", hand, {side * 0.022, -0.012, 0.024});
    thumb = add(name + "HandThumb2", thumb, thumb_direction * 0.034);
    thumb = add(name + "HandThumb3", thumb, thumb_direction * 0.030);
    end_site(thumb, thumb_direction * 0.026);
    for (const Finger& finger : kFingers) {
      int joint = hand;
      Vec3 offset(side * finger.base.x(), finger.base.y(), finger.base.z());
      for (int b = 0; b < 3; ++b) {
        joint = add(name + "Hand" + finger.name + std::to_string(b + 1), joint, offset);
        offset = Vec3(side * finger.bones[static_cast<std::size_t>(b)], 0.0, 0.0);
      }
      end_site(joint, Vec3(side * finger.tip, 0.0, 0.0));
    }
  }
  for (const double side : {1.0, -1.0}) {
    const std::string name = side > 0 ? "Left" : "Right";
    const int up_leg = add(name + "UpLeg", hips, {side * 0.09, -0.06, 0.0});
    const int leg = add(name + "Leg", up_leg, {0.0, -0.42, 0.005});
    const int foot = add(name + "Foot", leg, {0.0, -0.40, -0.015});
    // The ankle is 8 cm above the sole; the ball of the foot 2 cm, 12 cm in front.
    const int toes = add(name + "ToeBase", foot, {0.0, -0.06, 0.12});
    end_site(toes, {0.0, -0.02, 0.06});
  }
  return s;
}

}  // namespace orate::motion
