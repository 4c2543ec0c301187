#include "orate/motion/clip.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "orate/core/error.hpp"

namespace orate::motion {

Pose interpolate(const Pose& a, const Pose& b, double t) {
  if (a.rotations.size() != b.rotations.size() || a.translations.size() != b.translations.size())
    fail("interpolate: poses of {} and {} joints", a.rotations.size(), b.rotations.size());
  if (!(t >= 0.0 && t <= 1.0)) fail("interpolate: t = {} is outside [0, 1]", t);
  Pose out;
  out.rotations.resize(a.rotations.size());
  out.translations.resize(a.translations.size());
  for (std::size_t j = 0; j < a.rotations.size(); ++j) {
    out.rotations[j] = slerp_shortest(a.rotations[j], b.rotations[j], t);
    out.translations[j] = (1.0 - t) * a.translations[j] + t * b.translations[j];
  }
  return out;
}

Pose sample(const Clip& clip, double seconds) {
  if (clip.frames.empty()) fail("sample: the clip has no frames");
  if (!std::isfinite(seconds)) fail("sample: time {} is not finite", seconds);
  const double position = std::clamp(seconds * clip.frame_rate, 0.0,
                                     static_cast<double>(clip.frame_count() - 1));
  const auto before = static_cast<std::size_t>(std::floor(position));
  const std::size_t after = std::min(before + 1, clip.frames.size() - 1);
  const double t = position - static_cast<double>(before);
  if (t <= 0.0 || before == after) return clip.frames[before];
  return interpolate(clip.frames[before], clip.frames[after], t);
}

Clip resample(const Clip& clip, double frame_rate) {
  if (!(frame_rate > 0.0 && frame_rate <= 1000.0))
    fail("resample: frame rate {} is outside (0, 1000]", frame_rate);
  if (clip.frames.empty()) fail("resample: the clip has no frames");
  Clip out;
  out.skeleton = clip.skeleton;
  out.frame_rate = frame_rate;
  const auto count = std::max<long>(
      1, std::lround(static_cast<double>(clip.frame_count()) * frame_rate / clip.frame_rate));
  out.frames.reserve(static_cast<std::size_t>(count));
  for (long f = 0; f < count; ++f)
    out.frames.push_back(sample(clip, static_cast<double>(f) / frame_rate));
  return out;
}

Clip slice(const Clip& clip, int first_frame, int end_frame) {
  if (first_frame < 0 || first_frame >= end_frame || end_frame > clip.frame_count())
    fail("slice: frames [{}, {}) are not a non-empty range inside the clip's {} frames",
         first_frame, end_frame, clip.frame_count());
  Clip out;
  out.skeleton = clip.skeleton;
  out.frame_rate = clip.frame_rate;
  out.frames.assign(clip.frames.begin() + first_frame, clip.frames.begin() + end_frame);
  return out;
}

Clip change_length_unit(const Clip& clip, double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale))
    fail("change_length_unit: scale {} must be a positive number", scale);
  Clip out = clip;
  for (int j = 0; j < out.skeleton.size(); ++j) {
    out.skeleton.set_offset(j, clip.skeleton.joint(j).offset * scale);
    if (const auto& end = clip.skeleton.joint(j).end_site) out.skeleton.set_end_site(j, *end * scale);
  }
  for (Pose& pose : out.frames) {
    for (Vec3& translation : pose.translations) translation *= scale;
  }
  return out;
}

Clip change_basis(const Clip& clip, const Mat3& rotation) {
  if (!rotation.allFinite() || !(rotation * rotation.transpose()).isIdentity(1e-9) ||
      rotation.determinant() < 0.0)
    fail("change_basis: the matrix is not a rotation");
  const Quat turn(rotation);
  const Quat back = turn.conjugate();
  Clip out = clip;
  for (int j = 0; j < out.skeleton.size(); ++j) {
    out.skeleton.set_offset(j, rotation * clip.skeleton.joint(j).offset);
    if (const auto& end = clip.skeleton.joint(j).end_site)
      out.skeleton.set_end_site(j, rotation * *end);
  }
  // World' = C * World * C^-1 per joint keeps every relative rotation expressed in the turned
  // axes; a root's world position turns with C.
  for (Pose& pose : out.frames) {
    for (std::size_t j = 0; j < pose.rotations.size(); ++j) {
      pose.rotations[j] = (turn * pose.rotations[j] * back).normalized();
      pose.translations[j] = rotation * pose.translations[j];
    }
  }
  return out;
}

Mat3 z_up_to_y_up() { return Eigen::AngleAxisd(-std::numbers::pi / 2.0, Vec3::UnitX()).toRotationMatrix(); }

}  // namespace orate::motion
