// Skeletons, poses, clips and forward kinematics.
//
//   using namespace orate::motion;
//   Skeleton skeleton;
//   int hips = skeleton.add_joint({.name = "Hips", .offset = {0, 90, 0},
//                                  .channels = default_root_channels()});
//   int spine = skeleton.add_joint({.name = "Spine", .parent = hips, .offset = {0, 10, 0}});
//   Pose pose = skeleton.rest_pose();
//   pose.rotations[spine] = quat_from_euler_degrees({0, 20, 0}, EulerOrder{});
//   std::vector<Transform> world = forward_kinematics(skeleton, pose);
//   Vec3 spine_position = world[spine].position;
//
// A joint's local transform is translate(translation) * rotate(rotation); a pose stores both for
// every joint (translation defaults to the joint's offset). Joints are stored parents first, so a
// single pass in index order computes world transforms. Lengths are in the file's unit (BVH files
// come in centimetres or metres; see change_length_unit in clip.hpp).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "orate/motion/quaternion.hpp"

namespace orate::motion {

// One animated degree of freedom of a joint, as a BVH CHANNELS line names it.
enum class Channel { x_position, y_position, z_position, x_rotation, y_rotation, z_rotation };

std::string_view channel_name(Channel channel);  // "Xposition", ..., "Zrotation"
std::optional<Channel> parse_channel_name(std::string_view name);  // case-insensitive
bool is_rotation(Channel channel);
Axis channel_axis(Channel channel);

// Xposition Yposition Zposition Zrotation Xrotation Yrotation (the usual root layout).
std::vector<Channel> default_root_channels();
// Zrotation Xrotation Yrotation.
std::vector<Channel> default_joint_channels();

struct Joint {
  std::string name;
  int parent = -1;  // index of the parent joint (always below this joint's index); -1 for a root
  Vec3 offset = Vec3::Zero();  // translation from the parent in the rest pose
  std::vector<Channel> channels = default_joint_channels();  // BVH layout, each at most once
  std::optional<Vec3> end_site = std::nullopt;  // BVH "End Site" offset of a leaf, when the file had one
};

struct Pose {
  std::vector<Quat> rotations;    // local, one per joint
  std::vector<Vec3> translations;  // local, one per joint
};

class Skeleton {
 public:
  // Appends a joint and returns its index. Throws orate::Error when the name is empty or already
  // used, the parent is not an existing joint, or a channel repeats.
  int add_joint(Joint joint);

  int size() const { return static_cast<int>(joints_.size()); }
  bool empty() const { return joints_.empty(); }
  const Joint& joint(int index) const { return joints_.at(static_cast<std::size_t>(index)); }
  const std::vector<Joint>& joints() const { return joints_; }

  std::optional<int> find(std::string_view name) const;  // exact name
  int index_of(std::string_view name) const;             // throws orate::Error when absent
  std::vector<int> children(int index) const;
  bool is_ancestor(int ancestor, int joint) const;  // true when ancestor == joint

  // Total number of channels (values per BVH frame).
  int channel_count() const;
  // Rotation order of a joint: the order of its rotation channels; joints with fewer than three
  // rotation channels fill the missing axes after the listed ones.
  EulerOrder rotation_order(int index) const;

  // Identity rotations, translations = offsets.
  Pose rest_pose() const;

  // Changes a joint's rest offset (used by unit conversion and skeleton editing).
  void set_offset(int index, const Vec3& offset);
  void set_end_site(int index, const std::optional<Vec3>& end_site);

 private:
  std::vector<Joint> joints_;
  std::unordered_map<std::string, int> by_name_;
};

struct Transform {
  Quat rotation = Quat::Identity();
  Vec3 position = Vec3::Zero();
  Vec3 apply(const Vec3& point) const { return position + rotation * point; }
};

// A sequence of poses at a fixed frame rate. Frame i is at time i / frame_rate; the clip lasts
// frame_count / frame_rate seconds.
struct Clip {
  Skeleton skeleton;
  double frame_rate = 30.0;  // frames per second, > 0
  std::vector<Pose> frames;

  int frame_count() const { return static_cast<int>(frames.size()); }
  double duration() const { return static_cast<double>(frames.size()) / frame_rate; }
};

// World transforms of every joint. Throws orate::Error when the pose does not fit the skeleton.
std::vector<Transform> forward_kinematics(const Skeleton& skeleton, const Pose& pose);
// Same, into a caller-owned buffer (resized to the joint count) to avoid allocation in loops.
void forward_kinematics(const Skeleton& skeleton, const Pose& pose, std::vector<Transform>& world);

// Throws orate::Error naming `context` when the pose has the wrong size or a non-finite value.
void check_pose(const Skeleton& skeleton, const Pose& pose, std::string_view context);

}  // namespace orate::motion
