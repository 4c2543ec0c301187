#include "orate/face/face_track.hpp"

#include <cmath>

#include "orate/core/error.hpp"

namespace orate::face {

FaceTrack FaceTrack::neutral(double fps, int frame_count, bool with_rotations,
                             Seconds start_time) {
  if (!(fps > 0.0 && fps <= 1000.0)) fail("face track: fps {} is outside (0, 1000]", fps);
  if (frame_count < 0) fail("face track: negative frame count {}", frame_count);
  FaceTrack track;
  track.fps = fps;
  track.start_time = start_time;
  track.frame_count = frame_count;
  track.weights.assign(static_cast<std::size_t>(frame_count) * kBlendShapeCount, 0.0f);
  if (with_rotations)
    track.rotations.assign(static_cast<std::size_t>(frame_count) * kRotationCount, 0.0f);
  return track;
}

std::vector<float> FaceTrack::curve(BlendShape shape) const {
  std::vector<float> out(static_cast<std::size_t>(frame_count));
  for (int i = 0; i < frame_count; ++i) out[static_cast<std::size_t>(i)] = at(i, shape);
  return out;
}

float FaceTrack::sample(BlendShape shape, Seconds t) const {
  if (frame_count == 0) return 0.0f;
  double position = (t - start_time) * fps;
  if (position <= 0.0) return at(0, shape);
  if (position >= frame_count - 1) return at(frame_count - 1, shape);
  int lower = static_cast<int>(std::floor(position));
  auto fraction = static_cast<float>(position - lower);
  return at(lower, shape) * (1.0f - fraction) + at(lower + 1, shape) * fraction;
}

void check_face_track(const FaceTrack& track) {
  if (!(track.fps > 0.0 && track.fps <= 1000.0))
    fail("face track: fps {} is outside (0, 1000]", track.fps);
  if (track.frame_count < 0) fail("face track: negative frame count {}", track.frame_count);
  if (!std::isfinite(track.start_time)) fail("face track: start time is not finite");
  auto frames = static_cast<std::size_t>(track.frame_count);
  if (track.weights.size() != frames * kBlendShapeCount)
    fail("face track: {} weights for {} frames of {} channels", track.weights.size(), frames,
         kBlendShapeCount);
  if (!track.rotations.empty() && track.rotations.size() != frames * kRotationCount)
    fail("face track: {} rotation values for {} frames of {} rotations", track.rotations.size(),
         frames, kRotationCount);
  for (int i = 0; i < track.frame_count; ++i) {
    for (BlendShape shape : all_blend_shapes()) {
      float w = track.at(i, shape);
      if (!std::isfinite(w) || w < 0.0f || w > 1.0f)
        fail("face track: frame {}, {}: weight {} is outside [0, 1]", i, name(shape), w);
    }
  }
  for (std::size_t k = 0; k < track.rotations.size(); ++k)
    if (!std::isfinite(track.rotations[k]))
      fail("face track: frame {}, {}: rotation is not finite", k / kRotationCount,
           livelink_name(all_rotations()[k % kRotationCount]));
}

}  // namespace orate::face
