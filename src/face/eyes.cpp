#include "orate/face/eyes.hpp"

#include <algorithm>
#include <cmath>

#include "face_random.hpp"
#include "orate/core/error.hpp"

namespace orate::face {

namespace {

// Names the stage in option errors.
constexpr const char* kWhat = "eyes";

using detail::smoothstep;

constexpr std::uint64_t kSalt = 0x45594553u;  // "EYES"
constexpr double kCloseShare = 0.3;           // of a blink's duration spent closing
// Saccade duration grows with amplitude: about 21 ms + 2.2 ms per degree (Carpenter 1988).
constexpr double kSaccadeBaseSeconds = 0.021, kSaccadeSecondsPerDegree = 0.0022;
constexpr double kRadiansToDegrees = 57.29577951308232;
// A pause at least this long before a phrase makes its start a "thinking" moment.
constexpr double kThinkingPauseSeconds = 0.3;
// A small saccade stays within this of the camera (radians), so fixations do not wander off.
constexpr double kFixationRadius = 0.05;

void check(const EyeOptions& o) {
  check_option(kWhat, "rest_blinks_per_minute", o.rest_blinks_per_minute, 0, 60);
  check_option(kWhat, "speech_blinks_per_minute", o.speech_blinks_per_minute, 0, 60);
  check_option(kWhat, "boundary_blink_probability", o.boundary_blink_probability, 0, 1);
  check_option(kWhat, "gaze_shift_blink_probability", o.gaze_shift_blink_probability, 0, 1);
  check_option(kWhat, "double_blink_probability", o.double_blink_probability, 0, 1);
  check_option(kWhat, "max_blink_seconds", o.max_blink_seconds, 0.05, 1);
  check_option(kWhat, "min_blink_seconds", o.min_blink_seconds, 0.05, o.max_blink_seconds);
  check_option(kWhat, "refractory_seconds", o.refractory_seconds, 0.2, 5);
  check_option(kWhat, "max_interval_seconds", o.max_interval_seconds, o.refractory_seconds, 60);
  check_option(kWhat, "aversion_probability", o.aversion_probability, 0, 1);
  check_option(kWhat, "thinking_aversion_probability", o.thinking_aversion_probability, 0, 1);
  check_option(kWhat, "aversion_radians", o.aversion_radians, 0, 0.6);
  check_option(kWhat, "saccades_per_second", o.saccades_per_second, 0, 5);
  check_option(kWhat, "saccade_radians", o.saccade_radians, 0, 0.2);
  check_option(kWhat, "drift_radians", o.drift_radians, 0, 0.1);
}

double saccade_seconds(double yaw, double pitch) {
  return kSaccadeBaseSeconds +
         kSaccadeSecondsPerDegree * kRadiansToDegrees * std::hypot(yaw, pitch);
}

bool speaking(const FaceCues& cues, Seconds t) {
  return std::any_of(cues.phrases.begin(), cues.phrases.end(),
                     [&](const PhraseCue& p) { return t >= p.start && t <= p.end; });
}

}  // namespace

EyeAnimation animate_eyes(const FaceCues& cues, const FaceTrack& grid, const EyeOptions& o) {
  check(o);
  EyeAnimation eyes;
  eyes.track = FaceTrack::neutral(grid.fps, grid.frame_count, false, grid.start_time);
  if (grid.frame_count == 0) return eyes;
  detail::Random random(o.seed, kSalt);
  const Seconds begin = grid.start_time, end = grid.frame_time(grid.frame_count - 1);

  // Gaze: aversions at phrase starts, small saccades in between.
  struct Aversion {
    Seconds start, back;
    double yaw, pitch;
  };
  std::vector<Aversion> aversions;
  for (std::size_t i = 0; i < cues.phrases.size(); ++i) {
    const auto& phrase = cues.phrases[i];
    const Seconds gap = i == 0 ? phrase.start - begin : phrase.start - cues.phrases[i - 1].end;
    const bool thinking = phrase.question || gap >= kThinkingPauseSeconds;
    if (!random.chance(thinking ? o.thinking_aversion_probability : o.aversion_probability))
      continue;
    Seconds start = std::max(begin, phrase.start - random.uniform(0.1, 0.4));
    if (!aversions.empty() && start < aversions.back().back + 0.3) continue;
    Seconds back = std::min(end, start + random.uniform(0.6, 1.4));
    const double side = random.chance(0.5) ? 1.0 : -1.0;
    // Thinking looks up more often than down.
    const double pitch =
        o.aversion_radians * (thinking ? random.uniform(-0.7, 0.2) : random.uniform(-0.4, 0.5));
    aversions.push_back({start, back, side * o.aversion_radians * random.uniform(0.6, 1.2), pitch});
  }
  {
    double yaw = 0.0, pitch = 0.0;  // current fixation
    std::size_t next = 0;
    Seconds t = begin + random.exponential(1.0 / std::max(o.saccades_per_second, 1e-3));
    auto shift = [&](Seconds at, double to_yaw, double to_pitch, bool aversion) {
      eyes.shifts.push_back(
          {at, saccade_seconds(to_yaw - yaw, to_pitch - pitch), to_yaw, to_pitch, aversion});
      yaw = to_yaw;
      pitch = to_pitch;
    };
    while (true) {
      const Seconds aversion_at = next < aversions.size() ? aversions[next].start : 1e300;
      if (o.saccades_per_second > 0 && t < aversion_at && t <= end) {
        double to_yaw = std::clamp(yaw + o.saccade_radians * random.normal(), -kFixationRadius,
                                   kFixationRadius);
        double to_pitch = std::clamp(pitch + o.saccade_radians * random.normal(), -kFixationRadius,
                                     kFixationRadius);
        shift(t, to_yaw, to_pitch, false);
        t += random.exponential(1.0 / o.saccades_per_second);
        continue;
      }
      if (next >= aversions.size()) break;
      const auto& a = aversions[next++];
      shift(a.start, a.yaw, a.pitch, true);
      shift(a.back, o.saccade_radians * random.normal() * 0.5,
            o.saccade_radians * random.normal() * 0.5, false);
      t = std::max(t, a.back + random.exponential(1.0 / std::max(o.saccades_per_second, 1e-3)));
    }
  }

  // Blinks: candidates from the hazard, the phrase boundaries and the large gaze shifts.
  std::vector<Blink> candidates;
  for (Seconds t = begin;;) {
    // Thinning: draw at the higher rate, keep with the local rate's share.
    const double top = std::max(o.rest_blinks_per_minute, o.speech_blinks_per_minute) / 60.0;
    if (top <= 0.0) break;
    t += random.exponential(1.0 / top);
    if (t > end) break;
    const double rate =
        (speaking(cues, t) ? o.speech_blinks_per_minute : o.rest_blinks_per_minute) / 60.0;
    if (random.chance(rate / top)) candidates.push_back({t, 0.0, Blink::Cause::spontaneous});
  }
  for (const auto& phrase : cues.phrases)
    if (random.chance(o.boundary_blink_probability))
      candidates.push_back(
          {phrase.end + random.uniform(0.0, 0.15), 0.0, Blink::Cause::phrase_boundary});
  for (const auto& s : eyes.shifts)
    if (std::hypot(s.yaw, s.pitch) > 2.0 * o.saccade_radians || s.aversion)
      if (random.chance(o.gaze_shift_blink_probability))
        candidates.push_back(
            {s.start + s.duration + random.uniform(0.0, 0.1), 0.0, Blink::Cause::gaze_shift});
  std::sort(candidates.begin(), candidates.end(),
            [](const Blink& a, const Blink& b) { return a.start < b.start; });
  auto blink_duration = [&] {
    // Log-normal around 150 ms, inside the allowed range.
    return std::clamp(0.15 * std::exp(0.3 * random.normal()), o.min_blink_seconds,
                      o.max_blink_seconds);
  };
  // The closure lands on a frame: at 30 fps a 100 ms blink would otherwise be seen half shut.
  auto on_frame = [&](Blink b) {
    const double closed = b.start + kCloseShare * b.duration;
    const double snapped =
        grid.start_time + std::round((closed - grid.start_time) * grid.fps) / grid.fps;
    b.start += snapped - closed;
    return b;
  };
  // Nobody goes long without blinking: a gap longer than max_interval_seconds gets a
  // spontaneous blink somewhere in its last third.
  std::vector<Blink> filled;
  Seconds previous = begin;
  candidates.push_back({end, 0.0, Blink::Cause::spontaneous});
  for (const auto& candidate : candidates) {
    while (candidate.start - previous > o.max_interval_seconds) {
      previous += o.max_interval_seconds * random.uniform(0.67, 1.0);
      filled.push_back({previous, 0.0, Blink::Cause::spontaneous});
    }
    filled.push_back(candidate);
    previous = std::max(previous, candidate.start);
  }
  filled.pop_back();  // the end marker
  Seconds last = -1e300;
  for (auto candidate : filled) {
    if (candidate.start < begin || candidate.start > end) continue;
    if (candidate.start - last < o.refractory_seconds) continue;
    candidate.duration = blink_duration();
    auto blink = on_frame(candidate);
    eyes.blinks.push_back(blink);
    last = candidate.start;
    if (random.chance(o.double_blink_probability)) {
      Blink second{blink.start + blink.duration + random.uniform(0.05, 0.15), blink_duration(),
                   Blink::Cause::double_blink};
      if (second.start <= end) eyes.blinks.push_back(on_frame(second));
    }
  }

  // Curves.
  std::size_t shift_index = 0;
  double from_yaw = 0.0, from_pitch = 0.0, drift_yaw = 0.0, drift_pitch = 0.0;
  const double dt = 1.0 / grid.fps;
  // Ornstein-Uhlenbeck drift with a 1 s time constant and the asked standard deviation.
  const double keep = std::exp(-dt), kick = o.drift_radians * std::sqrt(1.0 - keep * keep);
  for (int f = 0; f < grid.frame_count; ++f) {
    const Seconds t = grid.frame_time(f);
    while (shift_index < eyes.shifts.size() &&
           eyes.shifts[shift_index].start + eyes.shifts[shift_index].duration <= t) {
      from_yaw = eyes.shifts[shift_index].yaw;
      from_pitch = eyes.shifts[shift_index].pitch;
      ++shift_index;
    }
    double yaw = from_yaw, pitch = from_pitch;
    if (shift_index < eyes.shifts.size() && eyes.shifts[shift_index].start < t) {
      const auto& s = eyes.shifts[shift_index];
      const double share = smoothstep((t - s.start) / s.duration);
      yaw += share * (s.yaw - from_yaw);
      pitch += share * (s.pitch - from_pitch);
    }
    drift_yaw = keep * drift_yaw + kick * random.normal();
    drift_pitch = keep * drift_pitch + kick * random.normal();
    yaw += drift_yaw;
    pitch += drift_pitch;
    auto put = [&](BlendShape shape, double value) {
      eyes.track.set(f, shape, static_cast<float>(std::clamp(value, 0.0, 1.0)));
    };
    // Yaw > 0 (towards the subject's right) turns the left eye in and the right eye out.
    put(BlendShape::eyeLookInLeft, yaw / kEyeYawRadians);
    put(BlendShape::eyeLookOutLeft, -yaw / kEyeYawRadians);
    put(BlendShape::eyeLookOutRight, yaw / kEyeYawRadians);
    put(BlendShape::eyeLookInRight, -yaw / kEyeYawRadians);
    put(BlendShape::eyeLookDownLeft, pitch / kEyePitchRadians);
    put(BlendShape::eyeLookDownRight, pitch / kEyePitchRadians);
    put(BlendShape::eyeLookUpLeft, -pitch / kEyePitchRadians);
    put(BlendShape::eyeLookUpRight, -pitch / kEyePitchRadians);
    double lid = 0.0;
    for (const auto& b : eyes.blinks) {
      if (t <= b.start || t >= b.start + b.duration) continue;
      const double closed = b.start + kCloseShare * b.duration;
      lid = std::max(lid, t < closed
                              ? smoothstep((t - b.start) / (closed - b.start))
                              : 1.0 - smoothstep((t - closed) / (b.start + b.duration - closed)));
    }
    // The frame the closure was snapped to is exactly shut.
    for (const auto& b : eyes.blinks)
      if (std::abs(t - (b.start + kCloseShare * b.duration)) < 1e-6) lid = 1.0;
    put(BlendShape::eyeBlinkLeft, lid);
    put(BlendShape::eyeBlinkRight, lid);
  }
  return eyes;
}

}  // namespace orate::face
