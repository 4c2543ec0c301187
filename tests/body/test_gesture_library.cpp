#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "orate/body/gesture_library.hpp"
#include "orate/body/annotation.hpp"
#include "orate/body/build.hpp"
#include "orate/body/gesture_realiser.hpp"
#include "orate/motion/bvh.hpp"
#include "orate/core/error.hpp"
#include "orate/motion/default_skeleton.hpp"
#include "test_data.hpp"

namespace orate::body {
namespace {

using motion::Bone;
using motion::Vec3;

constexpr const char* kLibrary = R"({
  "format": "orate-gestures", "version": 1,
  "rest": {"left": {"wrist": "low side close", "palm": "inward", "shape": "relaxed"},
           "right": {"wrist": "low side close", "palm": "inward", "shape": "relaxed"}},
  "gestures": [
    {"name": "stop_palm", "kind": "stop", "phases": [
      {"phase": "preparation", "seconds": 0.35,
       "right": {"wrist": "chest near near", "palm": "forward", "shape": "open"}},
      {"phase": "stroke", "seconds": 0.2, "overshoot": 0.2,
       "right": {"wrist": "chest near far", "palm": "forward", "shape": "open"}},
      {"phase": "hold", "seconds": 0.4},
      {"phase": "retraction", "seconds": 0.5}]},
    {"name": "yes_nod", "kind": "yes", "phases": [
      {"phase": "stroke", "seconds": 0.8, "head": {"move": "nod", "degrees": 12}}]},
    {"name": "beat_small", "phases": [
      {"phase": "preparation", "seconds": 0.2,
       "left": {"wrist": "belly near near", "palm": "inward", "shape": "relaxed"}},
      {"phase": "stroke", "seconds": 0.15,
       "left": {"wrist": "low near near", "palm": "down", "shape": "relaxed"}},
      {"phase": "retraction", "seconds": 0.4}]}
  ]})";

GestureLibrary library() { return parse_gesture_library(kLibrary, "test.json"); }

// The test library with a brisk form for its semantic gestures.
GestureLibrary brisk_library() {
  std::string text = kLibrary;
  text.insert(text.rfind('}'), R"(, "brisk": {"movement": 0.6, "hold": 0.35, "amplitude": 0.8})");
  return parse_gesture_library(text, "test.json");
}

std::string error_for(const std::string& edit_from, const std::string& edit_to) {
  std::string text = kLibrary;
  const auto at = text.find(edit_from);
  EXPECT_NE(at, std::string::npos) << edit_from;
  text.replace(at, edit_from.size(), edit_to);
  return test::error_of([&] { parse_gesture_library(text, "test.json"); });
}

TEST(GestureLibrary, ReadsGesturesPhasesAndKeyPoses) {
  const GestureLibrary lib = library();
  ASSERT_EQ(lib.gestures.size(), 3u);
  const Gesture& stop = lib.gestures[0];
  EXPECT_EQ(stop.name, "stop_palm");
  EXPECT_EQ(stop.kind, text::SemanticKind::stop);
  ASSERT_EQ(stop.phases.size(), 4u);
  EXPECT_EQ(stop.phases[1].kind, PhaseKind::stroke);
  EXPECT_DOUBLE_EQ(stop.phases[1].overshoot, 0.2);
  ASSERT_TRUE(stop.phases[1].right);
  EXPECT_EQ(stop.phases[1].right->wrist.depth, Depth::far);
  EXPECT_EQ(stop.phases[1].right->palm, Palm::forward);
  EXPECT_FALSE(stop.phases[1].left);
  EXPECT_EQ(lib.gestures[1].phases[0].head, HeadMove::nod);
  EXPECT_FALSE(lib.gestures[2].kind);  // a beat
}

TEST(GestureLibrary, BadInputNamesTheGesturePhaseAndField) {
  EXPECT_NE(error_for("\"kind\": \"stop\"", "\"kind\": \"halt\"").find("gesture 'stop_palm': unknown kind 'halt'"), std::string::npos);
  EXPECT_NE(error_for("\"chest near far\"", "\"chest near\"").find("phase 1: right: wrist 'chest near' must be three words"), std::string::npos);
  EXPECT_NE(error_for("\"chest near far\"", "\"chest near yonder\"").find("unknown depth 'yonder'"), std::string::npos);
  EXPECT_NE(error_for("\"palm\": \"forward\", \"shape\": \"open\"}},\n      {\"phase\": \"stroke\"", "\"palm\": \"sideways\", \"shape\": \"open\"}},\n      {\"phase\": \"stroke\"").find("unknown palm 'sideways'"), std::string::npos);
  EXPECT_NE(error_for("\"seconds\": 0.35", "\"seconds\": -1").find("field 'seconds' is -1"), std::string::npos);
  EXPECT_NE(error_for("\"overshoot\": 0.2", "\"overshot\": 0.2").find("unknown field 'overshot'"), std::string::npos);
  EXPECT_NE(error_for("{\"phase\": \"stroke\", \"seconds\": 0.8,", "{\"phase\": \"hold\", \"seconds\": 0.8,").find("gesture 'yes_nod': has no stroke phase"), std::string::npos);
  EXPECT_NE(error_for("\"name\": \"beat_small\"", "\"name\": \"stop_palm\"").find("the name is used twice"), std::string::npos);
  EXPECT_NE(error_for("\"move\": \"nod\"", "\"move\": \"bob\"").find("unknown move 'bob'"), std::string::npos);
  EXPECT_NE(error_for("\"version\": 1", "\"version\": 2").find("version 2 is not supported"), std::string::npos);
  EXPECT_NE(test::error_of([] { parse_gesture_library("{nope", "x.json"); }).find("x.json: not valid JSON"), std::string::npos);
  EXPECT_NE(test::error_of([] { load_gesture_library("/nonexistent/g.json"); }).find("/nonexistent/g.json"), std::string::npos);
}

struct Rig {
  motion::Skeleton skeleton = motion::default_skeleton();
  motion::BoneMap bones = motion::map_bones(skeleton);
  GestureSpace space{skeleton, bones};
  Vec3 at(const motion::Clip& clip, int frame, Bone bone) const {
    return motion::forward_kinematics(skeleton, clip.frames[static_cast<std::size_t>(frame)])
        [static_cast<std::size_t>(bones.require(bone))].position;
  }
};

TEST(GestureLibrary, ReadsTheBriskForm) {
  EXPECT_FALSE(library().brisk);
  const GestureLibrary lib = brisk_library();
  ASSERT_TRUE(lib.brisk);
  EXPECT_DOUBLE_EQ(lib.brisk->movement, 0.6);
  EXPECT_DOUBLE_EQ(lib.brisk->hold, 0.35);
  EXPECT_DOUBLE_EQ(lib.brisk->amplitude, 0.8);
  const auto brisk_error = [](const std::string& brisk) {
    std::string text = kLibrary;
    text.insert(text.rfind('}'), ", \"brisk\": " + brisk);
    return test::error_of([&] { parse_gesture_library(text, "test.json"); });
  };
  EXPECT_NE(brisk_error(R"({"movement": 0.1})").find("test.json: brisk: field 'movement' is 0.1"), std::string::npos);
  EXPECT_NE(brisk_error(R"({"speed": 2})").find("brisk: unknown field 'speed'"), std::string::npos);
  EXPECT_NE(brisk_error("true").find("brisk must be an object"), std::string::npos);
}

TEST(Realise, StartsAndEndsAtRestAndStrikesAtTheStroke) {
  const Rig rig;
  const GestureLibrary lib = library();
  const RealisedGesture take = realise(rig.space, lib, lib.gestures[0], {.vary = false, .breathe = false, .sway = false});
  const double fps = take.clip.frame_rate;
  // 0.3 lead-in + 1.45 of phases + 0.3 tail.
  EXPECT_NEAR(take.clip.duration(), 2.05 + 1.0 / fps, 1.0 / fps);
  EXPECT_NEAR(take.start, 0.3, 1e-9);
  EXPECT_NEAR(take.stroke, 0.85, 1e-9);
  EXPECT_NEAR(take.end, 1.75, 1e-9);
  EXPECT_EQ(take.kind, text::SemanticKind::stop);
  const Vec3 rest = rig.space.wrist_position(Side::right, lib.rest_right.wrist);
  EXPECT_LT((rig.at(take.clip, 0, Bone::right_hand) - rest).norm(), 1e-6);
  EXPECT_LT((rig.at(take.clip, take.clip.frame_count() - 1, Bone::right_hand) - rest).norm(), 1e-6);
  // At the stroke the wrist is past its target (overshoot), then settles on it (within the arm's
  // reach: "far" nearly straightens the arm).
  const Vec3 target = rig.space.wrist_position(Side::right, {Height::chest, Lateral::near, Depth::far});
  const int stroke_frame = static_cast<int>(std::lround(take.stroke * fps));
  const int settled = static_cast<int>(std::lround((take.stroke + 0.2) * fps));
  EXPECT_GT(rig.at(take.clip, stroke_frame, Bone::right_hand).z(), target.z() + 0.01);
  EXPECT_LT((rig.at(take.clip, settled, Bone::right_hand) - target).norm(), 5e-3);
  const int held = static_cast<int>(std::lround((take.stroke + 0.35) * fps));
  EXPECT_LT((rig.at(take.clip, settled, Bone::right_hand) - rig.at(take.clip, held, Bone::right_hand)).norm(), 1e-9);
  // The other hand stays at rest.
  const Vec3 left_rest = rig.space.wrist_position(Side::left, lib.rest_left.wrist);
  EXPECT_LT((rig.at(take.clip, stroke_frame, Bone::left_hand) - left_rest).norm(), 1e-6);
}

TEST(Realise, ARaisedHandDriftsThroughAHold) {
  const Rig rig;
  const GestureLibrary lib = library();
  // The stop gesture holds 0.4 s after its stroke settles (0.12 s): with seeded variation the
  // wrist moves a centimetre or a few through it, without it not at all.
  const auto travel = [&](const RealiseOptions& options) {
    const RealisedGesture take = realise(rig.space, lib, lib.gestures[0], options);
    const double fps = take.clip.frame_rate;
    const int settled = static_cast<int>(std::lround((take.stroke + 0.15) * fps));
    const int held = static_cast<int>(std::lround((take.stroke + 0.33) * fps));
    return (rig.at(take.clip, held, Bone::right_hand) - rig.at(take.clip, settled, Bone::right_hand)).norm();
  };
  EXPECT_LT(travel({.vary = false, .breathe = false, .sway = false}), 1e-9);
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    const double moved = travel({.seed = seed, .breathe = false, .sway = false});
    EXPECT_GT(moved, 0.004) << seed;
    EXPECT_LT(moved, 0.05) << seed;
  }
}

TEST(Realise, BriskFormIsQuickerAndSmaller) {
  const Rig rig;
  const GestureLibrary lib = brisk_library();
  const RealiseOptions plain{.vary = false, .breathe = false, .sway = false};
  RealiseOptions quick = plain;
  quick.brisk = true;
  const RealisedGesture normal = realise(rig.space, lib, lib.gestures[0], plain);
  const RealisedGesture brisk = realise(rig.space, lib, lib.gestures[0], quick);
  // Preparation 0.35 and stroke 0.2 s at 0.6, the hold's 0.4 s at 0.35, the retraction at 0.6.
  EXPECT_NEAR(brisk.start, 0.3, 1e-9);
  EXPECT_NEAR(brisk.stroke, 0.3 + 0.6 * 0.55, 1e-9);
  EXPECT_NEAR(brisk.end, 0.3 + 0.6 * 1.05 + 0.35 * 0.4, 1e-9);
  // At the hold's end the wrist lies 0.8 as far from the gesture space's centre (in front of
  // the belly).
  const Vec3 centre = rig.space.wrist_position(Side::right, {Height::belly, Lateral::near, Depth::near});
  const auto held = [&](const RealisedGesture& take, double hold_end) {
    const int frame = static_cast<int>(std::lround(hold_end * take.clip.frame_rate));
    return (rig.at(take.clip, frame, Bone::right_hand) - centre).norm();
  };
  EXPECT_NEAR(held(brisk, 0.3 + 0.6 * 0.55 + 0.35 * 0.4) / held(normal, 1.25), 0.8, 0.02);
  EXPECT_NE(test::error_of([&] { realise(rig.space, library(), lib.gestures[0], quick); })
                .find("the library has no brisk form"), std::string::npos);
}

TEST(Realise, MovesSmoothly) {
  const Rig rig;
  const GestureLibrary lib = library();
  const RealisedGesture take = realise(rig.space, lib, lib.gestures[0], {.vary = false, .breathe = false, .sway = false, .fps = 120.0});
  // Minimum-jerk moves: speed starts and ends at zero and changes gradually. A minimum-jerk
  // move's steepest change is 3.1 times its peak speed over its length (here 0.2 s at 120 fps:
  // 13% of the peak a frame); a step in velocity would show as far more.
  std::vector<double> speed;
  for (int f = 1; f < take.clip.frame_count(); ++f)
    speed.push_back((rig.at(take.clip, f, Bone::right_hand) - rig.at(take.clip, f - 1, Bone::right_hand)).norm() * 120.0);
  const double peak = *std::max_element(speed.begin(), speed.end());
  EXPECT_GT(peak, 0.5);  // m/s: a stroke is fast
  for (std::size_t i = 1; i < speed.size(); ++i) EXPECT_LT(std::abs(speed[i] - speed[i - 1]), 0.15 * peak) << i;
  EXPECT_LT(speed.front(), 1e-6);
  EXPECT_LT(speed.back(), 1e-6);
}

TEST(Realise, MirrorsSeedsAndVariesRepeats) {
  const Rig rig;
  const GestureLibrary lib = library();
  const RealisedGesture right = realise(rig.space, lib, lib.gestures[0], {.vary = false, .sway = false});
  const RealisedGesture left = realise(rig.space, lib, lib.gestures[0], {.vary = false, .mirror = true, .sway = false});
  const int f = static_cast<int>(std::lround(right.stroke * right.clip.frame_rate));
  const Vec3 a = rig.at(right.clip, f, Bone::right_hand), b = rig.at(left.clip, f, Bone::left_hand);
  EXPECT_NEAR(a.x(), -b.x(), 1e-6);
  EXPECT_NEAR(a.y(), b.y(), 1e-6);
  EXPECT_NEAR(a.z(), b.z(), 1e-6);
  const RealisedGesture one = realise(rig.space, lib, lib.gestures[0], {.seed = 1});
  const RealisedGesture again = realise(rig.space, lib, lib.gestures[0], {.seed = 1});
  const RealisedGesture other = realise(rig.space, lib, lib.gestures[0], {.seed = 2});
  ASSERT_EQ(one.clip.frame_count(), again.clip.frame_count());
  const int g = static_cast<int>(std::lround(one.stroke * one.clip.frame_rate));
  EXPECT_EQ(rig.at(one.clip, g, Bone::right_hand), rig.at(again.clip, g, Bone::right_hand));
  const int h = static_cast<int>(std::lround(other.stroke * other.clip.frame_rate));
  EXPECT_GT((rig.at(one.clip, g, Bone::right_hand) - rig.at(other.clip, h, Bone::right_hand)).norm(), 0.005);
}

TEST(Realise, NodsTheHeadAndBreathes) {
  const Rig rig;
  const GestureLibrary lib = library();
  const RealisedGesture take = realise(rig.space, lib, lib.gestures[1], {.vary = false});
  // The face's forward axis (+Z at rest) dips during the nod and comes back.
  auto facing = [&](int frame) {
    const auto world = motion::forward_kinematics(rig.skeleton, take.clip.frames[static_cast<std::size_t>(frame)]);
    return (world[static_cast<std::size_t>(rig.bones.require(Bone::head))].rotation * Vec3::UnitZ()).eval();
  };
  double lowest = 0.0;
  for (int f = 0; f < take.clip.frame_count(); ++f) lowest = std::min(lowest, facing(f).y());
  EXPECT_LT(lowest, -std::sin(10.0 * 3.14159265 / 180.0));  // about 12 degrees down
  // Before and after, only the breathing's chest bend (1.2 degrees) tilts it.
  EXPECT_NEAR(facing(0).y(), 0.0, 0.025);
  EXPECT_NEAR(facing(take.clip.frame_count() - 1).y(), 0.0, 0.025);
  // Breathing moves the chest a little even when the hands rest.
  const auto chest = rig.bones.require(Bone::chest);
  double turned = 0.0;
  for (int f = 0; f < take.clip.frame_count(); ++f)
    turned = std::max(turned, take.clip.frames[static_cast<std::size_t>(f)].rotations[static_cast<std::size_t>(chest)].angularDistance(motion::Quat::Identity()));
  EXPECT_GT(turned, 0.005);
  EXPECT_LT(turned, 0.05);
  EXPECT_THROW(realise(rig.space, lib, lib.gestures[1], {.fps = 0.0}), Error);
}

TEST(Realise, LeansTwistsAndShrugsWithTheHandsRidingOnTheChest) {
  const Rig rig;
  std::string text = kLibrary;
  const std::string hold = "{\"phase\": \"hold\", \"seconds\": 0.4}";
  text.replace(text.find(hold), hold.size(),
               "{\"phase\": \"hold\", \"seconds\": 0.4, \"body\": {\"lean\": 15, \"twist\": 20, \"shrug\": 10}}");
  const GestureLibrary lib = parse_gesture_library(text, "test.json");
  ASSERT_TRUE(lib.gestures[0].phases[2].body);
  const RealiseOptions still{.vary = false, .breathe = false, .sway = false};
  const RealisedGesture plain = realise(rig.space, library(), library().gestures[0], still);
  const RealisedGesture leaning = realise(rig.space, lib, lib.gestures[0], still);
  const int held = static_cast<int>(std::lround(1.25 * 30.0));  // the hold's end
  auto world = [&](const RealisedGesture& g) {
    return motion::forward_kinematics(rig.skeleton, g.clip.frames[static_cast<std::size_t>(held)]);
  };
  const auto a = world(plain), b = world(leaning);
  auto at = [&](const std::vector<motion::Transform>& w, Bone bone) {
    return w[static_cast<std::size_t>(rig.bones.require(bone))];
  };
  // Leaning forward brings the head forward and down; twisting left turns the chest's front
  // towards +X; the shoulders rise.
  EXPECT_GT(at(b, Bone::head).position.z(), at(a, Bone::head).position.z() + 0.07);
  EXPECT_GT((at(b, Bone::upper_chest).rotation * Vec3::UnitZ()).x(), 0.2);
  EXPECT_GT(at(b, Bone::left_upper_arm).position.y() - at(b, Bone::upper_chest).position.y(),
            at(a, Bone::left_upper_arm).position.y() - at(a, Bone::upper_chest).position.y() + 0.005);
  // The wrist keeps its place relative to the chest.
  const auto relative = [&](const std::vector<motion::Transform>& w) {
    const motion::Transform chest = at(w, Bone::upper_chest);
    return (chest.rotation.conjugate() * (at(w, Bone::right_hand).position - chest.position)).eval();
  };
  EXPECT_LT((relative(a) - relative(b)).norm(), 2e-3);
  // Upright again after the retraction.
  const auto last = motion::forward_kinematics(rig.skeleton, leaning.clip.frames.back());
  EXPECT_NEAR(at(last, Bone::head).position.z(), at(motion::forward_kinematics(rig.skeleton, plain.clip.frames.back()), Bone::head).position.z(), 1e-9);
  EXPECT_NE(error_for("\"overshoot\": 0.2", "\"overshoot\": 0.2, \"body\": {\"lean\": 50}").find("field 'lean' is 50"), std::string::npos);
}

TEST(Realise, ShiftsTheWeightWithTheFeetPlanted) {
  const Rig rig;
  const GestureLibrary lib = library();
  // The idle-like nod gesture, long enough to see the sway.
  const RealisedGesture take = realise(rig.space, lib, lib.gestures[1], {.seed = 4, .lead_in = 3.0, .tail = 3.0});
  const Vec3 left_foot = rig.at(take.clip, 0, Bone::left_foot), right_foot = rig.at(take.clip, 0, Bone::right_foot);
  double low = 1e9, high = -1e9;
  for (int f = 0; f < take.clip.frame_count(); ++f) {
    EXPECT_LT((rig.at(take.clip, f, Bone::left_foot) - left_foot).norm(), 1e-6) << f;
    EXPECT_LT((rig.at(take.clip, f, Bone::right_foot) - right_foot).norm(), 1e-6) << f;
    const double x = rig.at(take.clip, f, Bone::hips).x();
    low = std::min(low, x);
    high = std::max(high, x);
  }
  // A few centimetres from side to side (2% of the 0.82 m leg either way at most).
  EXPECT_GT(high - low, 0.01);
  EXPECT_LT(high - low, 0.04);
  // The feet stay on their rest spots: the sway bends the knees, it does not slide the feet.
  const auto rest = motion::forward_kinematics(rig.skeleton, rig.skeleton.rest_pose());
  EXPECT_LT((left_foot - rest[static_cast<std::size_t>(rig.bones.require(Bone::left_foot))].position).norm(), 1e-6);
}

TEST(Realise, HandsAndFingersTrailTheirKeysAndSettle) {
  const Rig rig;
  const GestureLibrary lib = library();
  RealiseOptions plain{.vary = false, .breathe = false, .sway = false, .secondary = false, .fps = 120.0};
  RealiseOptions loose = plain;
  loose.secondary = true;
  const RealisedGesture a = realise(rig.space, lib, lib.gestures[0], plain);
  const RealisedGesture b = realise(rig.space, lib, lib.gestures[0], loose);
  auto hand = [&](const RealisedGesture& g, int f) {
    return motion::forward_kinematics(rig.skeleton, g.clip.frames[static_cast<std::size_t>(f)])
        [static_cast<std::size_t>(rig.bones.require(Bone::right_hand))];
  };
  // The wrist's path is the same; the hand's turn lags during the preparation's fast rise.
  double largest_lag = 0.0;
  const int prep_end = static_cast<int>(std::lround(0.65 * 120.0));
  for (int f = 0; f <= prep_end; ++f) {
    EXPECT_LT((hand(a, f).position - hand(b, f).position).norm(), 1e-9) << f;
    largest_lag = std::max(largest_lag, hand(a, f).rotation.angularDistance(hand(b, f).rotation));
  }
  EXPECT_GT(largest_lag, 2.0 * 3.14159265 / 180.0);
  EXPECT_LT(largest_lag, 45.0 * 3.14159265 / 180.0);
  // By the hold's end it has settled on the planned turn, and the fingers on their curls.
  const int settled = static_cast<int>(std::lround(1.24 * 120.0));
  EXPECT_LT(hand(a, settled).rotation.angularDistance(hand(b, settled).rotation), 1.0 * 3.14159265 / 180.0);
  const int index = rig.bones.require(Bone::right_index_intermediate);
  EXPECT_LT(a.clip.frames[static_cast<std::size_t>(settled)].rotations[static_cast<std::size_t>(index)]
                .angularDistance(b.clip.frames[static_cast<std::size_t>(settled)].rotations[static_cast<std::size_t>(index)]),
            1.0 * 3.14159265 / 180.0);
  // And it stays smooth: the spring never turns the hand faster than the planned motion's
  // fastest turn by more than a little (its overshoot), so there is no jump.
  double planned = 0.0, sprung = 0.0;
  for (int f = 1; f < b.clip.frame_count(); ++f) {
    planned = std::max(planned, hand(a, f).rotation.angularDistance(hand(a, f - 1).rotation));
    sprung = std::max(sprung, hand(b, f).rotation.angularDistance(hand(b, f - 1).rotation));
  }
  EXPECT_LT(sprung, 1.3 * planned);
}

TEST(GestureTakes, BuildAMotionDatabaseWithTheirKinds) {
  const GestureLibrary lib = library();
  const auto dir = test::temp_dir("gesture_takes");
  const auto written = write_gesture_takes(lib, dir, {.variants = 2, .seed = 5});
  ASSERT_EQ(written.size(), 6u);
  // Centimetre BVH on the default skeleton, with a sidecar naming the kind and stroke.
  const motion::Clip take = motion::read_bvh(dir / "stop_palm_1.bvh");
  EXPECT_NEAR(take.skeleton.joint(0).offset.y(), 96.0, 1e-6);
  const auto note = read_sidecar(dir / "stop_palm_1.json");
  ASSERT_TRUE(note);
  ASSERT_EQ(note->segments.size(), 1u);
  EXPECT_EQ(note->segments[0].kind, text::SemanticKind::stop);
  ASSERT_TRUE(note->segments[0].stroke);
  EXPECT_GT(*note->segments[0].stroke, *note->segments[0].start);
  // The segment reaches 0.13 s into the rest on either side of the gesture (after the 0.3 s
  // lead-in), so the database joins gestures where the hands rest.
  ASSERT_TRUE(note->segments[0].start && note->segments[0].end);
  EXPECT_NEAR(*note->segments[0].start, 0.3 - 0.13, 1e-9);
  EXPECT_LT(*note->segments[0].end, take.duration());
  const auto beat = read_sidecar(dir / "beat_small_2.json");
  ASSERT_TRUE(beat);
  EXPECT_TRUE(beat->segments.empty());
  // The second variant is the mirror image: the stop is done with the left hand.
  const motion::Clip mirrored = motion::read_bvh(dir / "stop_palm_2.bvh");
  const auto bones = motion::map_bones(mirrored.skeleton);
  const int apex = static_cast<int>(std::lround(*read_sidecar(dir / "stop_palm_2.json")->segments[0].stroke * 30.0));
  const auto world = motion::forward_kinematics(mirrored.skeleton, mirrored.frames[static_cast<std::size_t>(apex)]);
  EXPECT_GT(world[static_cast<std::size_t>(bones.require(Bone::left_hand))].position.y(),
            world[static_cast<std::size_t>(bones.require(Bone::right_hand))].position.y() + 20.0);

  BuildOptions build;
  build.graph.connect_components = true;
  const MotionDatabase db = build_motion_database(dir, build);
  bool stop = false, yes = false;
  for (const MotionNode& node : db.nodes) {
    stop |= node.kind == text::SemanticKind::stop;
    yes |= node.kind == text::SemanticKind::yes;
  }
  EXPECT_TRUE(stop);
  EXPECT_TRUE(yes);
  EXPECT_THROW(write_gesture_takes(lib, dir, {.variants = 0}), Error);

  // A gesture that must not be mirrored ("left" done with the right hand would mean right).
  std::string text = kLibrary;
  const std::string name = "{\"name\": \"stop_palm\", ";
  text.replace(text.find(name), name.size(), name + "\"mirror\": false, ");
  const GestureLibrary fixed = parse_gesture_library(text, "test.json");
  EXPECT_FALSE(fixed.gestures[0].mirrorable);
  const auto fixed_dir = test::temp_dir("gesture_takes_fixed");
  write_gesture_takes(fixed, fixed_dir, {.variants = 2});
  const motion::Clip second = motion::read_bvh(fixed_dir / "stop_palm_2.bvh");
  const int peak = static_cast<int>(std::lround(*read_sidecar(fixed_dir / "stop_palm_2.json")->segments[0].stroke * 30.0));
  const auto at_peak = motion::forward_kinematics(second.skeleton, second.frames[static_cast<std::size_t>(peak)]);
  EXPECT_GT(at_peak[static_cast<std::size_t>(bones.require(Bone::right_hand))].position.y(),
            at_peak[static_cast<std::size_t>(bones.require(Bone::left_hand))].position.y() + 20.0);
}

TEST(GestureTakes, SemanticGesturesComeInTheirBriskFormToo) {
  const auto dir = test::temp_dir("gesture_takes_brisk");
  const auto written = write_gesture_takes(brisk_library(), dir, {.variants = 1});
  std::vector<std::string> names;
  for (const auto& path : written) names.push_back(path.filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"stop_palm_1.bvh", "stop_palm_brisk_1.bvh", "yes_nod_1.bvh",
                                             "yes_nod_brisk_1.bvh", "beat_small_1.bvh"}));
  const auto brisk = read_sidecar(dir / "stop_palm_brisk_1.json");
  ASSERT_TRUE(brisk);
  ASSERT_EQ(brisk->segments.size(), 1u);
  EXPECT_EQ(brisk->segments[0].kind, text::SemanticKind::stop);
  EXPECT_LT(motion::read_bvh(dir / "stop_palm_brisk_1.bvh").duration(),
            motion::read_bvh(dir / "stop_palm_1.bvh").duration() - 0.4);
}

TEST(BuiltInLibrary, CoversEveryKindTwiceWithBeatsAndIdle) {
  const GestureLibrary lib = load_gesture_library(ORATE_GESTURE_LIBRARY);
  std::map<text::SemanticKind, int> kinds;
  int beats = 0;
  double idle_seconds = 0.0;
  const Rig rig;
  for (const Gesture& gesture : lib.gestures) {
    if (gesture.kind) ++kinds[*gesture.kind];
    else if (gesture.name.rfind("idle_", 0) == 0)
      idle_seconds += realise(rig.space, lib, gesture, {.vary = false}).clip.duration();
    else ++beats;
    // Left and right keep their meaning: never mirrored.
    if (gesture.kind == text::SemanticKind::left || gesture.kind == text::SemanticKind::right) {
      EXPECT_FALSE(gesture.mirrorable) << gesture.name;
    }
  }
  for (int k = 0; k < static_cast<int>(text::SemanticKind::clip); ++k)
    EXPECT_GE(kinds[static_cast<text::SemanticKind>(k)], 2) << text::to_string(static_cast<text::SemanticKind>(k));
  EXPECT_GE(beats, 30);
  EXPECT_TRUE(lib.brisk);  // quick forms for words that come close together
  // Two variants of each idle take: several minutes of rest motion.
  EXPECT_GE(2.0 * idle_seconds, 150.0);
}

}  // namespace
}  // namespace orate::body
