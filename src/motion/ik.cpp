#include "orate/motion/ik.hpp"

#include <algorithm>
#include <cmath>

#include "orate/core/error.hpp"

namespace orate::motion {

namespace {

// Below this fraction of a length, a distance counts as zero (a folded chain, a straight one).
constexpr double kDegenerate = 1e-9;

std::size_t u(int i) {
  return static_cast<std::size_t>(i);
}

void check_chain(const Skeleton& skeleton, const std::vector<Transform>& world,
                 const TwoBoneChain& chain, const Pose& pose, const TwoBoneIkOptions& options) {
  if (!(options.max_reach > 0.0 && options.max_reach <= 1.0))
    fail("two-bone IK: max_reach {} is outside (0, 1]", options.max_reach);
  const int n = skeleton.size();
  if (static_cast<int>(world.size()) != n || static_cast<int>(pose.rotations.size()) != n ||
      static_cast<int>(pose.translations.size()) != n)
    fail(
        "two-bone IK: world transforms ({}) or pose ({} joints) do not fit the skeleton's {} "
        "joints",
        world.size(), pose.rotations.size(), n);
  for (const int j : {chain.upper, chain.lower, chain.end})
    if (j < 0 || j >= n)
      fail("two-bone IK: joint index {} is outside the skeleton's {} joints", j, n);
  if (skeleton.joint(chain.lower).parent != chain.upper ||
      skeleton.joint(chain.end).parent != chain.lower)
    fail("two-bone IK: '{}' -> '{}' -> '{}' is not a parent-child chain",
         skeleton.joint(chain.upper).name, skeleton.joint(chain.lower).name,
         skeleton.joint(chain.end).name);
}

// The unit component of v perpendicular to unit axis `e`, or zero when it is shorter than
// kDegenerate * scale.
Vec3 perpendicular(const Vec3& v, const Vec3& e, double scale) {
  const Vec3 p = v - v.dot(e) * e;
  const double norm = p.norm();
  return norm > kDegenerate * scale ? Vec3(p / norm) : Vec3::Zero();
}

// Rotation taking the orthonormal frame (x0, y0, x0 × y0) onto (x1, y1, x1 × y1).
Quat frame_rotation(const Vec3& x0, const Vec3& y0, const Vec3& x1, const Vec3& y1) {
  Mat3 from, to;
  from << x0, y0, x0.cross(y0);
  to << x1, y1, x1.cross(y1);
  return Quat(Mat3(to * from.transpose())).normalized();
}

}  // namespace

Vec3 solve_two_bone_ik(const Skeleton& skeleton, const std::vector<Transform>& world,
                       const TwoBoneChain& chain, const Vec3& target, const Vec3& pole_hint,
                       Pose& pose, const TwoBoneIkOptions& options) {
  check_chain(skeleton, world, chain, pose, options);
  const Transform& upper = world[u(chain.upper)];
  const Transform& lower = world[u(chain.lower)];
  const Transform& end = world[u(chain.end)];
  const Vec3 root = upper.position;
  const double a = (lower.position - root).norm();
  const double b = (end.position - lower.position).norm();
  if (!(a > 0.0) || !(b > 0.0))
    fail("two-bone IK: bone '{}' or '{}' has zero length", skeleton.joint(chain.upper).name,
         skeleton.joint(chain.lower).name);
  const double total = a + b;
  const double current = (end.position - root).norm();
  if (current <= kDegenerate * total) return end.position;

  // Bend plane: the root-to-end axis and the middle joint's offset from it (the pole); a straight
  // chain takes the hint, then any perpendicular.
  const Vec3 axis = (end.position - root) / current;
  Vec3 bend = perpendicular(lower.position - root, axis, a);
  if (bend.isZero()) bend = perpendicular(pole_hint, axis, pole_hint.norm());
  if (bend.isZero()) bend = axis.unitOrthogonal();

  const Vec3 to_target = target - root;
  const double wanted = to_target.norm();
  const Vec3 direction = wanted > kDegenerate * total ? Vec3(to_target / wanted) : axis;
  // Never ask a chain to be straighter than max_reach unless it already is (no pop on the first
  // frame a straight chain is solved), nor shorter than its bones allow.
  const double longest = std::max(options.max_reach * total, current);
  const double shortest = std::abs(a - b) + kDegenerate * total;
  const double reach = std::clamp(wanted, std::min(shortest, longest), longest);

  // In-plane solve along the original axis: the middle joint at the law-of-cosines angle.
  const double cos_root =
      std::clamp((a * a + reach * reach - b * b) / (2.0 * a * reach), -1.0, 1.0);
  const double sin_root = std::sqrt(1.0 - cos_root * cos_root);
  const Vec3 middle = root + a * (cos_root * axis + sin_root * bend);
  const Vec3 tip = root + reach * axis;
  const Quat turn_upper = Quat::FromTwoVectors(lower.position - root, middle - root);
  const Quat turn_lower =
      Quat::FromTwoVectors(turn_upper * (end.position - lower.position), tip - middle);

  // Whole chain onto the target, the middle joint kept in the plane of the target line and the
  // original bend direction.
  const Vec3 target_bend = perpendicular(bend, direction, 1.0);
  const Quat swing = target_bend.isZero() ? Quat::FromTwoVectors(axis, direction)
                                          : frame_rotation(axis, bend, direction, target_bend);

  const Quat upper_world = (swing * turn_upper * upper.rotation).normalized();
  const Quat lower_world = (swing * turn_lower * turn_upper * lower.rotation).normalized();
  const int parent = skeleton.joint(chain.upper).parent;
  const Quat parent_world = parent < 0 ? Quat::Identity() : world[u(parent)].rotation;
  pose.rotations[u(chain.upper)] = (parent_world.inverse() * upper_world).normalized();
  pose.rotations[u(chain.lower)] = (upper_world.inverse() * lower_world).normalized();
  pose.rotations[u(chain.end)] = (lower_world.inverse() * end.rotation).normalized();
  return root + reach * direction;
}

}  // namespace orate::motion
