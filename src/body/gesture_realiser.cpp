// Realising authored gestures; see gesture_realiser.hpp and docs/gestures.md.
#include "orate/body/gesture_realiser.hpp"

#include <algorithm>
#include <tuple>
#include <cmath>
#include <array>
#include <random>

#include <nlohmann/json.hpp>

#include "orate/body/annotation.hpp"
#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/motion/bvh.hpp"
#include "orate/motion/clip.hpp"
#include "orate/motion/default_skeleton.hpp"
#include "orate/motion/ik.hpp"

namespace orate::body {
namespace {

using motion::Bone;
using motion::Quat;
using motion::Vec3;

constexpr double kPi = 3.14159265358979323846;
constexpr double kSettleSeconds = 0.12;   // an overshooting stroke's way back to its target
constexpr double kBreathHz = 0.25;        // 15 breaths a minute
constexpr double kBreathDegrees = 1.2;    // chest rise, as spine bend
// A standing speaker's weight moves from foot to foot: the hips sway sideways by this share of
// the leg's length over a seeded 5-8 s period, a little lowered so the knees have the slack.
constexpr double kSwayShare = 0.02;
// Secondary motion: the hand's turn and the fingers follow their keys through a damped spring
// (3.5 Hz, damping ratio 0.55), so they lag a fast stroke, overshoot a little and settle, as a
// loose wrist and fingers do. The wrist's path stays exact: it is the gesture's meaning.
constexpr double kSpringHz = 3.5;
constexpr double kSpringDamping = 0.55;
constexpr double kKneeSlackShare = 0.012;
// Seeded variation makes a raised hand drift through each hold: it sags this much (metres) and
// wanders by this much (standard deviation per axis) over the hold, so a held gesture is never
// frozen (a hold held exactly left the hands still for a third of a semantic gesture); holds
// shorter than kMinimumDriftSeconds after the hand's last key stay put.
constexpr double kHoldSagMetres = 0.015;
constexpr double kHoldDriftMetres = 0.008;
constexpr double kMinimumDriftSeconds = 0.1;
// A semantic take's segment (its database node) reaches this far into the rest before the
// preparation and after the retraction: 4 of the 5 frames (at 30 fps) that the database compares
// at a transition are then at rest, so the graph joins gestures where the hands rest, cheaply and
// smoothly (cut at the preparation and retraction, most gestures had only the two entries kept
// for every node, and joins into quick preparations reached 2.3x the in-clip jerk).
constexpr double kSegmentMarginSeconds = 0.13;

// Minimum-jerk progress: zero velocity and acceleration at both ends.
double min_jerk(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * t * (10.0 + t * (-15.0 + 6.0 * t));
}

// A track of timed keys (a hand's state, the torso's lean/twist/shrug) joined by minimum-jerk
// moves.
template <typename T>
struct Key {
  double time = 0.0;
  T value;
};
HandState mix(const HandState& a, const HandState& b, double s) { return blend(a, b, s); }
Vec3 mix(const Vec3& a, const Vec3& b, double s) { return a + s * (b - a); }

template <typename T>
T value_at(const std::vector<Key<T>>& keys, double t) {
  if (t <= keys.front().time) return keys.front().value;
  for (std::size_t k = 1; k < keys.size(); ++k)
    if (t < keys[k].time) {
      const double span = keys[k].time - keys[k - 1].time;
      return mix(keys[k - 1].value, keys[k].value,
                 span > 0.0 ? min_jerk((t - keys[k - 1].time) / span) : 1.0);
    }
  return keys.back().value;
}

// The track waits where it is until its phase begins (a hold before a retraction holds).
template <typename T>
void wait_until(std::vector<Key<T>>& keys, double time) {
  if (keys.back().time < time) keys.push_back({time, keys.back().value});
}

// One hand's keys over the gesture: rest, then one key per phase that moves it.
std::vector<Key<HandState>> hand_keys(const GestureSpace& space, Side side, const HandPose& rest,
                                      const Gesture& gesture, bool mirror, double start,
                                      const std::vector<double>& ends, double amplitude,
                                      std::mt19937_64& random, bool vary) {
  const HandState rest_state = hand_state(space, side, rest);
  const Vec3 centre = space.wrist_position(side, {Height::belly, Lateral::near, Depth::near});
  std::vector<Key<HandState>> keys{{0.0, rest_state}, {start, rest_state}};
  std::normal_distribution<double> jitter(0.0, vary ? 0.02 : 0.0);
  std::normal_distribution<double> drift(0.0, kHoldDriftMetres);
  for (std::size_t p = 0; p < gesture.phases.size(); ++p) {
    const GesturePhase& phase = gesture.phases[p];
    // Mirrored, the gesture's left hand plays on the right and back: the gesture space is
    // side-relative, so the same key pose mirrors by itself.
    const std::optional<HandPose>& pose = (side == Side::right) != mirror ? phase.right : phase.left;
    HandState state;
    if (pose) {
      state = hand_state(space, side, *pose);
      // The amplitude scales the key about the gesture space's centre, in front of the belly,
      // not about rest: scaled towards the hanging hand, a smaller point or offer lowered the
      // wrist until the forearm pointed at the camera (issue 18: the brisk "you" and "forward"
      // did not read from the front). A hand close to the body (on the chest for "self", palms
      // together for "thanks", beside the shoulder for "backward") goes to its place whatever
      // the amplitude.
      const bool on_body = pose->wrist.depth == Depth::close;
      state.wrist = centre + (on_body ? 1.0 : amplitude) * (state.wrist - centre) +
                    Vec3(jitter(random), jitter(random), jitter(random));
    } else if (phase.kind == PhaseKind::retraction) {
      state = rest_state;
    } else if (phase.kind == PhaseKind::hold && vary &&
               (keys.back().value.wrist - rest_state.wrist).norm() > kHoldDriftMetres &&
               ends[p] > keys.back().time + kMinimumDriftSeconds) {
      // A raised hand holding drifts a little, sagging and wandering, as a held hand does.
      state = keys.back().value;
      state.wrist += Vec3(drift(random), drift(random) - kHoldSagMetres, drift(random));
      keys.push_back({ends[p], state});
      continue;
    } else {
      continue;  // the hand keeps its last key
    }
    const double previous_end = p == 0 ? start : ends[p - 1];
    wait_until(keys, previous_end);
    if (phase.kind == PhaseKind::stroke && phase.overshoot > 0.0 && pose) {
      HandState past = state;
      past.wrist = state.wrist + phase.overshoot * (state.wrist - keys.back().value.wrist);
      keys.push_back({ends[p], past});
      const double next_end = p + 1 < ends.size() ? ends[p + 1] : ends[p] + kSettleSeconds;
      keys.push_back({std::min(ends[p] + kSettleSeconds, next_end), state});
    } else {
      keys.push_back({std::max(ends[p], previous_end), state});
    }
  }
  return keys;
}

// The torso's keys: lean, twist and shrug (degrees) at each phase end that sets them.
std::vector<Key<Vec3>> body_keys(const Gesture& gesture, double start,
                                 const std::vector<double>& ends, double amplitude, bool mirror) {
  std::vector<Key<Vec3>> keys{{0.0, Vec3::Zero()}, {start, Vec3::Zero()}};
  for (std::size_t p = 0; p < gesture.phases.size(); ++p) {
    const GesturePhase& phase = gesture.phases[p];
    Vec3 value;
    if (phase.body)
      // Mirrored, a twist turns the other way.
      value = Vec3(amplitude * phase.body->lean, (mirror ? -1.0 : 1.0) * amplitude * phase.body->twist,
                   amplitude * phase.body->shrug);
    else if (phase.kind == PhaseKind::retraction)
      value = Vec3::Zero();
    else
      continue;
    const double previous_end = p == 0 ? start : ends[p - 1];
    wait_until(keys, previous_end);
    keys.push_back({std::max(ends[p], previous_end), value});
  }
  return keys;
}

// A damped spring on the hand's turn (as a rotation vector) and finger curls, stepped once a
// frame (semi-implicit Euler; stable well past 30 fps for 3.5 Hz).
class HandSpring {
 public:
  explicit HandSpring(const HandState& start) : state_(start) {}
  const HandState& step(const HandState& target, double dt) {
    const double w = 2.0 * kPi * kSpringHz, k = w * w, c = 2.0 * kSpringDamping * w;
    // The turn: error as the rotation vector from the current turn to the target's.
    const Quat delta = (target.turn * state_.turn.conjugate()).normalized();
    const Eigen::AngleAxisd error(delta.w() < 0.0 ? Quat(-delta.coeffs()) : delta);
    const Vec3 e = error.angle() * error.axis();
    spin_ += dt * (k * e - c * spin_);
    if (spin_.norm() * dt > 1e-12)
      state_.turn = (Quat(Eigen::AngleAxisd(spin_.norm() * dt, spin_.normalized())) * state_.turn).normalized();
    auto spring = [&](double& x, double& v, double goal) {
      v += dt * (k * (goal - x) - c * v);
      x += dt * v;
    };
    for (std::size_t f = 0; f < 4; ++f) spring(state_.curls.fingers[f], rates_[f], target.curls.fingers[f]);
    spring(state_.curls.thumb_curl, rates_[4], target.curls.thumb_curl);
    spring(state_.curls.thumb_across, rates_[5], target.curls.thumb_across);
    spring(state_.curls.spread, rates_[6], target.curls.spread);
    state_.wrist = target.wrist;
    return state_;
  }

 private:
  HandState state_;
  Vec3 spin_ = Vec3::Zero();
  std::array<double, 7> rates_{};
};

// The head's movement at time t: pitch (nod, down positive), yaw (shake) and roll (tilt) in
// degrees, each with an envelope that starts and ends at zero.
Vec3 head_at(const Gesture& gesture, const std::vector<double>& starts,
             const std::vector<double>& ends, double t) {
  Vec3 angles = Vec3::Zero();
  for (std::size_t p = 0; p < gesture.phases.size(); ++p) {
    const GesturePhase& phase = gesture.phases[p];
    if (phase.head == HeadMove::none || t < starts[p] || t > ends[p]) continue;
    const double s = (t - starts[p]) / (ends[p] - starts[p]);
    const double envelope = std::sin(kPi * s);
    switch (phase.head) {
      case HeadMove::nod: angles.x() += phase.head_degrees * 0.5 * (1.0 - std::cos(4.0 * kPi * s)); break;
      case HeadMove::shake: angles.y() += phase.head_degrees * std::sin(4.0 * kPi * s) * envelope; break;
      case HeadMove::tilt: angles.z() += phase.head_degrees * envelope; break;
      case HeadMove::none: break;
    }
  }
  return angles;
}

Quat turn_degrees(const Quat& rest_world, const Vec3& axis, double degrees) {
  return joint_turn(rest_world, axis, degrees * kPi / 180.0);
}

}  // namespace

RealisedGesture realise(const GestureSpace& space, const GestureLibrary& library,
                        const Gesture& gesture, const RealiseOptions& options) {
  if (!(options.fps > 0.0 && options.fps <= 240.0)) fail("realise: fps {} is out of range", options.fps);
  if (!(options.lead_in >= 0.0 && options.lead_in <= 5.0) || !(options.tail >= 0.0 && options.tail <= 5.0))
    fail("realise: lead-in and tail must be in [0, 5] s");
  if (options.brisk && !library.brisk)
    fail("realise: gesture '{}': the library has no brisk form", gesture.name);
  std::mt19937_64 random(options.seed * 0x9E3779B97F4A7C15ull + 1);
  std::uniform_real_distribution<double> amplitude_draw(0.85, 1.15), tempo_draw(0.9, 1.1);
  const double amplitude =
      (options.vary ? amplitude_draw(random) : 1.0) * (options.brisk ? library.brisk->amplitude : 1.0);
  std::vector<double> starts, ends;
  double t = options.lead_in;
  for (const GesturePhase& phase : gesture.phases) {
    starts.push_back(t);
    const double brisk = !options.brisk ? 1.0
                         : phase.kind == PhaseKind::hold ? library.brisk->hold
                                                         : library.brisk->movement;
    t += phase.seconds * brisk * (options.vary ? tempo_draw(random) : 1.0);
    ends.push_back(t);
  }
  RealisedGesture out;
  out.kind = gesture.kind;
  out.start = options.lead_in;
  out.end = t;
  for (std::size_t p = 0; p < gesture.phases.size(); ++p)
    if (gesture.phases[p].kind == PhaseKind::stroke) {
      out.stroke = ends[p];
      break;
    }
  const auto left = hand_keys(space, Side::left, library.rest_left, gesture, options.mirror,
                              out.start, ends, amplitude, random, options.vary);
  const auto right = hand_keys(space, Side::right, library.rest_right, gesture, options.mirror,
                               out.start, ends, amplitude, random, options.vary);

  const motion::Skeleton& skeleton = space.skeleton();
  const motion::BoneMap& bones = space.bones();
  const auto& rest_world = space.rest_world();
  const auto torso_keys = body_keys(gesture, out.start, ends, amplitude, options.mirror);
  const auto head = bones.find(Bone::head);
  const auto neck = bones.find(Bone::neck);
  const auto chest = bones.find(Bone::chest);
  // The spine's joints share the torso's lean and twist; the hands ride on the top one.
  std::vector<std::pair<int, double>> spine_shares;
  for (const auto& [bone, share] : {std::pair{Bone::spine, 0.4}, std::pair{Bone::chest, 0.35},
                                    std::pair{Bone::upper_chest, 0.25}})
    if (auto joint = bones.find(bone)) spine_shares.push_back({*joint, share});
  const int carrier = bones.find(Bone::upper_chest).value_or(bones.find(Bone::chest).value_or(bones.require(Bone::spine)));
  const auto left_shoulder = bones.find(Bone::left_shoulder);
  const auto right_shoulder = bones.find(Bone::right_shoulder);
  const double phase_of_breath = std::uniform_real_distribution<double>(0.0, 1.0)(random);
  const double sway_period = std::uniform_real_distribution<double>(5.0, 8.0)(random);
  const double sway_phase = std::uniform_real_distribution<double>(0.0, 1.0)(random);
  const int hips = bones.require(Bone::hips);
  struct Leg {
    motion::TwoBoneChain chain;
    Vec3 foot;  // the foot joint's world position at rest: it stays planted
  };
  std::vector<Leg> legs;
  double leg_length = 0.0;
  for (const auto& [upper, lower, end] :
       {std::tuple{Bone::left_upper_leg, Bone::left_lower_leg, Bone::left_foot},
        std::tuple{Bone::right_upper_leg, Bone::right_lower_leg, Bone::right_foot}}) {
    const auto a = bones.find(upper), b = bones.find(lower), c = bones.find(end);
    if (!a || !b || !c) continue;
    legs.push_back({{*a, *b, *c}, rest_world[static_cast<std::size_t>(*c)].position});
    leg_length = std::max(leg_length, (rest_world[static_cast<std::size_t>(*a)].position -
                                       rest_world[static_cast<std::size_t>(*c)].position).norm());
  }
  out.clip.skeleton = skeleton;
  out.clip.frame_rate = options.fps;
  HandSpring left_spring(value_at(left, 0.0)), right_spring(value_at(right, 0.0));
  const int frames = std::max(2, static_cast<int>(std::lround((t + options.tail) * options.fps)) + 1);
  for (int f = 0; f < frames; ++f) {
    const double time = f / options.fps;
    motion::Pose pose = space.rest();
    // The weight shifting from foot to foot, the feet kept where they stand by the legs' IK.
    if (options.sway && legs.size() == 2) {
      const double sway = kSwayShare * leg_length * std::sin(2.0 * kPi * (time / sway_period + sway_phase));
      // The hips are the root: their translation is in world space.
      pose.translations[static_cast<std::size_t>(hips)] += Vec3(sway, -kKneeSlackShare * leg_length, 0.0);
      const auto standing = motion::forward_kinematics(skeleton, pose);
      for (const Leg& leg : legs)
        motion::solve_two_bone_ik(skeleton, standing, leg.chain, leg.foot, Vec3(0.0, 0.0, 1.0), pose);
    }
    // Breathing: the chest rises and falls a little all the time.
    if (chest && options.breathe) {
      const double bend = kBreathDegrees * std::sin(2.0 * kPi * (kBreathHz * time + phase_of_breath));
      pose.rotations[static_cast<std::size_t>(*chest)] =
          pose.rotations[static_cast<std::size_t>(*chest)] *
          turn_degrees(rest_world[static_cast<std::size_t>(*chest)].rotation, -Vec3::UnitX(), bend);
    }
    // The head: pitch about the left-right axis (+X; down is a turn of +Z towards -Y), yaw about
    // +Y, roll about +Z; the neck takes a third of it.
    const Vec3 angles = head_at(gesture, starts, ends, time);
    if (head && angles.squaredNorm() > 0.0)
      for (const auto& [joint, share] : {std::pair{*head, neck ? 2.0 / 3.0 : 1.0}, std::pair{neck.value_or(-1), 1.0 / 3.0}}) {
        if (joint < 0) continue;
        const Quat& rw = rest_world[static_cast<std::size_t>(joint)].rotation;
        const Quat turn = turn_degrees(rw, Vec3::UnitY(), share * angles.y()) *
                          turn_degrees(rw, Vec3::UnitX(), share * angles.x()) *
                          turn_degrees(rw, Vec3::UnitZ(), share * angles.z());
        pose.rotations[static_cast<std::size_t>(joint)] = pose.rotations[static_cast<std::size_t>(joint)] * turn;
      }
    // The torso: lean about the left-right axis (forward is +Z towards -Y: +X), twist about +Y
    // (towards the left: +Z towards +X), shrug raising each shoulder joint about the front axis.
    const Vec3 torso = value_at(torso_keys, time);
    for (const auto& [joint, share] : spine_shares) {
      const Quat& rw = rest_world[static_cast<std::size_t>(joint)].rotation;
      pose.rotations[static_cast<std::size_t>(joint)] =
          pose.rotations[static_cast<std::size_t>(joint)] *
          turn_degrees(rw, Vec3::UnitY(), share * torso.y()) * turn_degrees(rw, Vec3::UnitX(), share * torso.x());
    }
    for (const auto& [joint, up] : {std::pair{left_shoulder, 1.0}, std::pair{right_shoulder, -1.0}}) {
      if (!joint || torso.z() == 0.0) continue;
      const Quat& rw = rest_world[static_cast<std::size_t>(*joint)].rotation;
      pose.rotations[static_cast<std::size_t>(*joint)] =
          pose.rotations[static_cast<std::size_t>(*joint)] * turn_degrees(rw, Vec3::UnitZ(), up * torso.z());
    }
    // The hands' targets are body-relative: they move with the chest (lean, twist, breath).
    const auto world = motion::forward_kinematics(skeleton, pose);
    const motion::Transform& now = world[static_cast<std::size_t>(carrier)];
    const motion::Transform& then = rest_world[static_cast<std::size_t>(carrier)];
    const Quat carried = (now.rotation * then.rotation.conjugate()).normalized();
    for (const auto& [side, keys, spring] : {std::tuple{Side::left, &left, &left_spring},
                                             std::tuple{Side::right, &right, &right_spring}}) {
      const HandState planned = value_at(*keys, time);
      HandState state = options.secondary && f > 0 ? spring->step(planned, 1.0 / options.fps) : planned;
      state.wrist = now.position + carried * (state.wrist - then.position);
      state.turn = (carried * state.turn).normalized();
      apply_hand(space, side, state, pose);
    }
    out.clip.frames.push_back(std::move(pose));
  }
  return out;
}

std::vector<std::filesystem::path> write_gesture_takes(const GestureLibrary& library,
                                                       const std::filesystem::path& directory,
                                                       const TakeOptions& options) {
  if (options.variants < 1 || options.variants > 20)
    fail("gesture takes: {} variants a gesture is outside [1, 20]", options.variants);
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error || !std::filesystem::is_directory(directory))
    fail("{}: cannot make the takes folder ({})", directory.string(),
         error ? error.message() : "a file of that name exists");
  const motion::Skeleton skeleton = motion::default_skeleton();
  const motion::BoneMap bones = motion::map_bones(skeleton);
  const GestureSpace space(skeleton, bones);
  std::vector<std::filesystem::path> written;
  for (std::size_t g = 0; g < library.gestures.size(); ++g) {
    const Gesture& gesture = library.gestures[g];
    for (const bool brisk : {false, true}) {
      if (brisk && !(library.brisk && gesture.kind)) continue;
      for (int v = 0; v < options.variants; ++v) {
        RealiseOptions realise_options;
        // Brisk takes draw their own variation (seeds past any normal take's).
        realise_options.seed = options.seed * 1000003u + g * 101u + static_cast<std::uint64_t>(v) +
                               (brisk ? 50u : 0u);
        realise_options.mirror = gesture.mirrorable && v % 2 == 1;
        realise_options.fps = options.fps;
        realise_options.brisk = brisk;
        const RealisedGesture take = realise(space, library, gesture, realise_options);
        const std::string stem = fmt::format("{}{}_{}", gesture.name, brisk ? "_brisk" : "", v + 1);
        const std::filesystem::path bvh = directory / (stem + ".bvh");
        motion::write_bvh(bvh, motion::change_length_unit(take.clip, 100.0));
        nlohmann::ordered_json note = {{"format", kAnnotationFormat},
                                       {"version", kAnnotationVersion},
                                       {"style", {"orate-gestures", gesture.kind ? "semantic" : "beat"}},
                                       {"segments", nlohmann::json::array()}};
        const double end = std::min(take.clip.duration(), take.end + kSegmentMarginSeconds);
        if (gesture.kind)
          note["segments"].push_back({{"kind", text::to_string(*gesture.kind)},
                                      {"start", std::max(0.0, take.start - kSegmentMarginSeconds)},
                                      {"end", end},
                                      {"stroke", take.stroke}});
        write_text_file(directory / (stem + ".json"), note.dump(2) + "\n");
        written.push_back(bvh);
      }
    }
  }
  return written;
}

}  // namespace orate::body
