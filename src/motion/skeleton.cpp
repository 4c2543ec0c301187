#include "orate/motion/skeleton.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

#include "orate/core/strings.hpp"
#include "orate/core/error.hpp"

namespace orate::motion {

namespace {

constexpr std::array<std::string_view, 6> kChannelNames = {
    "Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};

bool finite(const Vec3& v) { return v.allFinite(); }

}  // namespace

std::string_view channel_name(Channel channel) {
  return kChannelNames[static_cast<std::size_t>(channel)];
}

std::optional<Channel> parse_channel_name(std::string_view name) {
  for (std::size_t i = 0; i < kChannelNames.size(); ++i) {
    if (iequals_ascii(name, kChannelNames[i])) return static_cast<Channel>(i);
  }
  return std::nullopt;
}

bool is_rotation(Channel channel) { return static_cast<int>(channel) >= 3; }

Axis channel_axis(Channel channel) { return static_cast<Axis>(static_cast<int>(channel) % 3); }

std::vector<Channel> default_root_channels() {
  return {Channel::x_position, Channel::y_position, Channel::z_position,
          Channel::z_rotation, Channel::x_rotation, Channel::y_rotation};
}

std::vector<Channel> default_joint_channels() {
  return {Channel::z_rotation, Channel::x_rotation, Channel::y_rotation};
}

int Skeleton::add_joint(Joint joint) {
  if (joint.name.empty()) fail("skeleton: joint {} has an empty name", joints_.size());
  if (by_name_.count(joint.name)) fail("skeleton: joint name '{}' is used twice", joint.name);
  if (joint.parent < -1 || joint.parent >= size())
    fail("skeleton: joint '{}' names parent {}, which is not an earlier joint", joint.name,
         joint.parent);
  if (joint.channels.size() > 6)
    fail("skeleton: joint '{}' has {} channels, at most 6", joint.name, joint.channels.size());
  for (std::size_t i = 0; i < joint.channels.size(); ++i) {
    for (std::size_t j = i + 1; j < joint.channels.size(); ++j) {
      if (joint.channels[i] == joint.channels[j])
        fail("skeleton: joint '{}' lists channel {} twice", joint.name,
             channel_name(joint.channels[i]));
    }
  }
  if (!finite(joint.offset) || (joint.end_site && !finite(*joint.end_site)))
    fail("skeleton: joint '{}' has a non-finite offset", joint.name);
  const int index = size();
  by_name_.emplace(joint.name, index);
  joints_.push_back(std::move(joint));
  return index;
}

std::optional<int> Skeleton::find(std::string_view name) const {
  auto it = by_name_.find(std::string(name));
  if (it == by_name_.end()) return std::nullopt;
  return it->second;
}

int Skeleton::index_of(std::string_view name) const {
  auto found = find(name);
  if (!found) fail("skeleton: no joint named '{}'", name);
  return *found;
}

std::vector<int> Skeleton::children(int index) const {
  std::vector<int> out;
  for (int j = index + 1; j < size(); ++j) {
    if (joints_[static_cast<std::size_t>(j)].parent == index) out.push_back(j);
  }
  return out;
}

bool Skeleton::is_ancestor(int ancestor, int joint) const {
  for (int j = joint; j >= 0; j = joints_[static_cast<std::size_t>(j)].parent) {
    if (j == ancestor) return true;
  }
  return false;
}

int Skeleton::channel_count() const {
  int count = 0;
  for (const auto& joint : joints_) count += static_cast<int>(joint.channels.size());
  return count;
}

EulerOrder Skeleton::rotation_order(int index) const {
  std::array<Axis, 3> axes{};
  std::array<bool, 3> used{};
  std::size_t n = 0;
  for (Channel channel : joint(index).channels) {
    if (!is_rotation(channel)) continue;
    axes[n++] = channel_axis(channel);
    used[static_cast<std::size_t>(channel_axis(channel))] = true;
  }
  for (std::size_t a = 0; a < 3 && n < 3; ++a) {
    if (!used[a]) axes[n++] = static_cast<Axis>(a);
  }
  return {axes[0], axes[1], axes[2]};
}

Pose Skeleton::rest_pose() const {
  Pose pose;
  pose.rotations.assign(joints_.size(), Quat::Identity());
  pose.translations.reserve(joints_.size());
  for (const auto& joint : joints_) pose.translations.push_back(joint.offset);
  return pose;
}

void Skeleton::set_offset(int index, const Vec3& offset) {
  if (!finite(offset)) fail("skeleton: joint '{}' given a non-finite offset", joint(index).name);
  joints_.at(static_cast<std::size_t>(index)).offset = offset;
}

void Skeleton::set_end_site(int index, const std::optional<Vec3>& end_site) {
  joints_.at(static_cast<std::size_t>(index)).end_site = end_site;
}

void check_pose(const Skeleton& skeleton, const Pose& pose, std::string_view context) {
  const auto n = static_cast<std::size_t>(skeleton.size());
  if (pose.rotations.size() != n || pose.translations.size() != n)
    fail("{}: pose has {} rotations and {} translations for a skeleton of {} joints", context,
         pose.rotations.size(), pose.translations.size(), n);
  for (std::size_t j = 0; j < n; ++j) {
    if (!pose.rotations[j].coeffs().allFinite() || !pose.translations[j].allFinite())
      fail("{}: joint '{}' has a non-finite value", context,
           skeleton.joint(static_cast<int>(j)).name);
  }
}

void forward_kinematics(const Skeleton& skeleton, const Pose& pose,
                        std::vector<Transform>& world) {
  const auto n = static_cast<std::size_t>(skeleton.size());
  if (pose.rotations.size() != n || pose.translations.size() != n)
    fail("forward kinematics: pose has {} joints, skeleton {}", pose.rotations.size(), n);
  world.resize(n);
  const auto& joints = skeleton.joints();
  for (std::size_t j = 0; j < n; ++j) {
    const int parent = joints[j].parent;
    if (parent < 0) {
      world[j].rotation = pose.rotations[j];
      world[j].position = pose.translations[j];
    } else {
      const Transform& up = world[static_cast<std::size_t>(parent)];
      world[j].rotation = up.rotation * pose.rotations[j];
      world[j].position = up.position + up.rotation * pose.translations[j];
    }
  }
}

std::vector<Transform> forward_kinematics(const Skeleton& skeleton, const Pose& pose) {
  std::vector<Transform> world;
  forward_kinematics(skeleton, pose, world);
  return world;
}

}  // namespace orate::motion
