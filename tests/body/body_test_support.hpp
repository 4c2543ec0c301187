// A tiny synthetic motion database for the body tests: humanoid takes with gesturing arms,
// written as BVH files with the motion module's writer.
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "../motion/motion_test_support.hpp"
#include <gtest/gtest.h>

#include "orate/body/build.hpp"
#include "orate/body/retrieval.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/bvh.hpp"
#include "test_data.hpp"

namespace orate::body::test {

// `seconds` of motion: both forearms swing with a strength that rises and falls `beats_per_second`
// times a second (so motion strength has clear minima), the hips sway a little.
inline motion::Clip make_gesture_clip(double seconds, double beats_per_second, double phase = 0.0) {
  using namespace orate::motion;
  Clip clip;
  clip.skeleton = motion::test::make_mixamo_skeleton();
  clip.frame_rate = 30.0;
  const BoneMap bones = map_bones(clip.skeleton);
  const int hips = bones.require(Bone::hips);
  const int left_arm = bones.require(Bone::left_upper_arm);
  const int right_arm = bones.require(Bone::right_upper_arm);
  const int left_forearm = bones.require(Bone::left_lower_arm);
  const int right_forearm = bones.require(Bone::right_lower_arm);
  const auto frames = static_cast<int>(std::lround(seconds * clip.frame_rate));
  for (int f = 0; f < frames; ++f) {
    const double t = f / clip.frame_rate;
    const double beat = std::sin(std::numbers::pi * beats_per_second * t + phase);
    const double swing = 50.0 * beat * beat;  // degrees; zero speed at every beat boundary
    Pose pose = clip.skeleton.rest_pose();
    const auto u = [](int j) { return static_cast<std::size_t>(j); };
    // Arms lowered (about Z), forearms bending in the arms' plane (about Z: not a twist).
    pose.rotations[u(left_arm)] = quat_from_euler_degrees({-60.0, 0.0, 0.0}, EulerOrder{});
    pose.rotations[u(right_arm)] = quat_from_euler_degrees({60.0, 0.0, 0.0}, EulerOrder{});
    pose.rotations[u(left_forearm)] = quat_from_euler_degrees({swing, 0.0, 0.0}, EulerOrder{});
    pose.rotations[u(right_forearm)] = quat_from_euler_degrees({-swing, 0.0, 0.0}, EulerOrder{});
    pose.translations[u(hips)] += Vec3(0.02 * std::sin(t), 0.0, 0.0);
    clip.frames.push_back(pose);
  }
  return clip;
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

// Three takes (two plain, one with a sidecar marking a "thanks" segment) in `dir`.
inline void write_tiny_database(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  motion::write_bvh(dir / "take_a.bvh", make_gesture_clip(6.0, 1.0));
  motion::write_bvh(dir / "take_b.bvh", make_gesture_clip(5.0, 1.3, 0.5));
  std::filesystem::create_directories(dir / "sub");
  motion::write_bvh(dir / "sub" / "take_c.bvh", make_gesture_clip(4.0, 0.8));
  write_text(dir / "sub" / "take_c.json",
             R"({"format": "orate-motion-annotation", "version": 1, "style": ["calm"],
                 "segments": [{"kind": "thanks", "start": 1.0, "end": 2.5}]})");
}

using orate::test::error_of;

// Onset envelope of speech with `rate` syllable pulses a second, at `fps` frames a second.
inline std::vector<float> pulse_envelope(double seconds, double fps, double rate) {
  const auto frames = static_cast<int>(std::lround(seconds * fps));
  std::vector<float> envelope(static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    const double phase = std::fmod(f / fps * rate, 1.0);
    envelope[static_cast<std::size_t>(f)] = static_cast<float>(std::exp(-phase * 8.0));
  }
  return envelope;
}

// The tiny database: its takes written under dir/takes, then built with the default options.
inline MotionDatabase build_tiny_database(const std::filesystem::path& dir) {
  write_tiny_database(dir / "takes");
  return build_motion_database(dir / "takes");
}

// A suite over the tiny database, built once per suite (in a temporary folder named by the
// suite), with speech of a steady syllable rhythm.
class TinyDatabaseTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string suite = ::testing::UnitTest::GetInstance()->current_test_suite()->name();
    db_ = new MotionDatabase(build_tiny_database(orate::test::temp_dir("body_" + suite)));
  }
  static void TearDownTestSuite() {
    delete db_;
    db_ = nullptr;
  }
  static RetrievalInput speech(double seconds) {
    RetrievalInput input;
    input.duration_seconds = seconds;
    input.onset_envelope = pulse_envelope(seconds, db_->frame_rate, 2.5);
    return input;
  }
  inline static MotionDatabase* db_ = nullptr;
};

}  // namespace orate::body::test
