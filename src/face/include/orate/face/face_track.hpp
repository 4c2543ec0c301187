// A face animation: ARKit-52 weights per frame at a fixed frame rate, with optional head and eye
// rotations (as Live Link Face records them).
//
//   auto track = orate::face::FaceTrack::neutral(30.0, 90);         // 3 s of the rest pose
//   track.set(12, orate::face::BlendShape::jawOpen, 0.4f);
//   float w = track.at(12, orate::face::BlendShape::jawOpen);
//   float between = track.sample(orate::face::BlendShape::jawOpen, 0.41);  // linear in time
//
// Frame i is at start_time + i / fps (seconds on the clock of the speech it animates, or of the
// capture's timecode for recordings).
#pragma once

#include <span>
#include <vector>

#include "orate/core/timeline.hpp"
#include "orate/face/arkit.hpp"

namespace orate::face {

struct FaceTrack {
  double fps = 30.0;         // frames per second; (0, 1000]
  Seconds start_time = 0.0;  // time of frame 0
  int frame_count = 0;
  std::vector<float> weights;    // frame-major: frame_count x kBlendShapeCount, each in [0, 1]
  std::vector<float> rotations;  // frame-major: frame_count x kRotationCount, or empty (none)

  // All weights zero (ARKit's rest pose), no rotations unless asked for (then zero).
  static FaceTrack neutral(double fps, int frame_count, bool with_rotations = false,
                           Seconds start_time = 0.0);

  bool has_rotations() const { return !rotations.empty(); }
  Seconds frame_time(int frame) const { return start_time + frame / fps; }
  Seconds duration() const { return frame_count / fps; }

  float at(int frame, BlendShape shape) const {
    return weights[static_cast<std::size_t>(frame) * kBlendShapeCount +
                   static_cast<std::size_t>(shape)];
  }
  void set(int frame, BlendShape shape, float value) {
    weights[static_cast<std::size_t>(frame) * kBlendShapeCount + static_cast<std::size_t>(shape)] =
        value;
  }
  float at(int frame, Rotation rotation) const {
    return rotations[static_cast<std::size_t>(frame) * kRotationCount +
                     static_cast<std::size_t>(rotation)];
  }
  std::span<float> frame(int frame_index) {
    return {weights.data() + static_cast<std::size_t>(frame_index) * kBlendShapeCount,
            static_cast<std::size_t>(kBlendShapeCount)};
  }
  std::span<const float> frame(int frame_index) const {
    return {weights.data() + static_cast<std::size_t>(frame_index) * kBlendShapeCount,
            static_cast<std::size_t>(kBlendShapeCount)};
  }

  // One channel over all frames.
  std::vector<float> curve(BlendShape shape) const;
  // The channel at time t, linear between the two neighbouring frames, held beyond the ends.
  // Zero for an empty track.
  float sample(BlendShape shape, Seconds t) const;
};

// Checks the invariants above; throws orate::Error naming the first violation (a bad frame rate,
// buffers of the wrong size, a weight outside [0, 1] or not finite, with its frame and channel).
void check_face_track(const FaceTrack& track);

}  // namespace orate::face
