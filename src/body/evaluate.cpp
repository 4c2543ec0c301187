#include "orate/body/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iterator>
#include <limits>
#include <string_view>
#include <vector>

#include "orate/core/error.hpp"
#include "orate/core/numeric.hpp"
#include "orate/motion/analysis.hpp"

namespace orate::body {
namespace {

// Names the stage in option errors.
constexpr const char* kWhat = "body evaluation";

using motion::Bone;
using motion::Clip;
using motion::Vec3;

constexpr double kMaxUnitsPerMetre = 10000.0;
constexpr double kMaxSmoothSeconds = 1.0;
constexpr double kMaxBeatWindowSeconds = 1.0;
constexpr double kMaxProminence = 10.0;
constexpr double kMaxSigmaSeconds = 1.0;
constexpr double kMaxShiftStepSeconds = 10.0;
constexpr double kMaxMinShiftSeconds = 60.0;
constexpr double kMaxLagSeconds = 2.0;
constexpr double kMaxDurationTolerance = 60.0;
constexpr double kMaxStrokeTolerance = 10.0;
constexpr int kMaxJoinWindowFrames = 30;
constexpr double kMinJerkPercentile = 50.0;
constexpr double kMaxContactHeightMetres = 1.0;
// The central third difference reads two frames on either side of the frame it is centred on.
constexpr int kJerkStencilReach = 2;
// Inside-clip jerk below this (leg lengths / s^3) counts as this: a static clip's joins divide
// by it instead of by zero.
constexpr double kJerkFloor = 1e-6;
// Times that equal a frame time up to rounding belong to that frame.
constexpr double kTimeEpsilon = 1e-9;
constexpr double kCentimetresPerMetre = 100.0;
constexpr double kSkatingPercentile = 95.0;
constexpr double kFloorPercentile = 5.0;
// guess_units_per_metre: plausible leg lengths (hip to ankle) in metres and in centimetres.
constexpr double kMinLegMetres = 0.3, kMaxLegMetres = 2.0;
constexpr double kMinLegCentimetres = 30.0, kMaxLegCentimetres = 200.0;

std::size_t u(int i) {
  return static_cast<std::size_t>(i);
}
int frames_of(double seconds, double rate) {
  return static_cast<int>(std::lround(seconds * rate));
}

void check_options(const BodyEvalOptions& o) {
  if (!o.up.allFinite() || o.up.norm() < 1e-9)
    fail("body evaluation: option up ({}, {}, {}) is not a direction", o.up.x(), o.up.y(),
         o.up.z());
  if (o.units_per_metre != 0.0)
    check_option(kWhat, "units_per_metre (0: guess)", o.units_per_metre, 0.0, kMaxUnitsPerMetre,
                 true);
  check_option(kWhat, "smooth_seconds", o.smooth_seconds, 0.0, kMaxSmoothSeconds, false);
  check_option(kWhat, "beat_window_seconds", o.beat_window_seconds, 0.0, kMaxBeatWindowSeconds,
               false);
  check_option(kWhat, "min_prominence", o.min_prominence, 0.0, kMaxProminence, false);
  check_option(kWhat, "beat_sigma_seconds", o.beat_sigma_seconds, 0.0, kMaxSigmaSeconds, true);
  check_option(kWhat, "shift_step_seconds", o.shift_step_seconds, 0.0, kMaxShiftStepSeconds, true);
  check_option(kWhat, "min_shift_seconds", o.min_shift_seconds, 0.0, kMaxMinShiftSeconds, true);
  check_option(kWhat, "max_lag_seconds", o.max_lag_seconds, 0.0, kMaxLagSeconds, false);
  check_option(kWhat, "duration_tolerance_seconds", o.duration_tolerance_seconds, 0.0,
               kMaxDurationTolerance, false);
  check_option(kWhat, "stroke_tolerance_seconds", o.stroke_tolerance_seconds, 0.0,
               kMaxStrokeTolerance, true);
  if (o.join_window_frames < 0 || o.join_window_frames > kMaxJoinWindowFrames)
    fail("body evaluation: option join_window_frames = {} is outside [0, {}]", o.join_window_frames,
         kMaxJoinWindowFrames);
  check_option(kWhat, "jerk_percentile", o.jerk_percentile, kMinJerkPercentile, 100.0, false);
  check_option(kWhat, "contact_height_metres", o.contact_height_metres, 0.0, kMaxContactHeightMetres, true);
  check_option(kWhat, "still_speed_cm_per_s", o.still_speed_cm_per_s, 0.0, 100.0, true);
  check_option(kWhat, "voice_fraction", o.voice_fraction, 0.0, 1.0, true);
  check_option(kWhat, "speaking_gap_seconds", o.speaking_gap_seconds, 0.0, 5.0, false);
  check_option(kWhat, "frozen_seconds", o.frozen_seconds, 0.0, 60.0, true);
  check_option(kWhat, "min_stroke_cm", o.min_stroke_cm, 0.0, 100.0, false);
  check_option(kWhat, "min_stroke_range_fraction", o.min_stroke_range_fraction, 0.0, 1.0, false);
  check_option(kWhat, "rest_seconds", o.rest_seconds, 0.0, 5.0, true);
  check_option(kWhat, "rest_height", o.rest_height, 0.0, 2.0, false);
}

void check_clip(const Clip& clip, std::string_view what, int min_frames) {
  if (!std::isfinite(clip.frame_rate) || clip.frame_rate <= 0.0)
    fail("body evaluation: {} has frame rate {}, not positive", what, clip.frame_rate);
  if (clip.frame_count() == 0) fail("body evaluation: {} has no frames", what);
  if (clip.frame_count() < min_frames)
    fail("body evaluation: {} has {} frames, this metric needs at least {}", what,
         clip.frame_count(), min_frames);
  for (int f = 0; f < clip.frame_count(); ++f)
    motion::check_pose(clip.skeleton, clip.frames[u(f)],
                       fmt::format("body evaluation: {}, frame {}", what, f));
}

double units_per_metre(const Clip& clip, const motion::BoneMap& bones, const BodyEvalOptions& o) {
  return o.units_per_metre > 0.0 ? o.units_per_metre : guess_units_per_metre(clip.skeleton, bones);
}

// Centred moving average over +-round(seconds * rate / 2) samples, shortened at the ends.
std::vector<double> moving_average(const std::vector<double>& values, double seconds, double rate) {
  return orate::moving_average<double>(values, frames_of(seconds * 0.5, rate));
}

double standard_deviation(std::span<const double> values) {
  double mean = 0.0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(values.size());
  double sum = 0.0;
  for (double v : values) sum += (v - mean) * (v - mean);
  return std::sqrt(sum / static_cast<double>(values.size()));
}

// Pearson correlation of a[first_a + i] and b[first_b + i], i in [0, count); 0 when either is
// constant.
double pearson(const std::vector<double>& a, int first_a, const std::vector<double>& b, int first_b,
               int count) {
  double mean_a = 0.0, mean_b = 0.0;
  for (int i = 0; i < count; ++i) {
    mean_a += a[u(first_a + i)];
    mean_b += b[u(first_b + i)];
  }
  mean_a /= count;
  mean_b /= count;
  double ab = 0.0, aa = 0.0, bb = 0.0;
  for (int i = 0; i < count; ++i) {
    const double x = a[u(first_a + i)] - mean_a, y = b[u(first_b + i)] - mean_b;
    ab += x * y;
    aa += x * x;
    bb += y * y;
  }
  return aa > 0.0 && bb > 0.0 ? ab / std::sqrt(aa * bb) : 0.0;
}

// Score over beats against ascending `targets`.
double alignment_sorted(std::span<const double> beats, const std::vector<double>& targets,
                        double sigma) {
  if (beats.empty()) return 0.0;
  double sum = 0.0;
  for (double beat : beats) {
    const auto next = std::lower_bound(targets.begin(), targets.end(), beat);
    double nearest = std::numeric_limits<double>::infinity();
    if (next != targets.end()) nearest = *next - beat;
    if (next != targets.begin()) nearest = std::min(nearest, beat - *std::prev(next));
    sum += std::exp(-nearest * nearest / (2.0 * sigma * sigma));
  }
  return sum / static_cast<double>(beats.size());
}

void check_speech(const SpeechRhythm& speech, double clip_duration, const BodyEvalOptions& o) {
  if (!std::isfinite(speech.duration) || speech.duration <= 0.0)
    fail("body evaluation: speech duration {} s is not positive", speech.duration);
  if (std::abs(clip_duration - speech.duration) > o.duration_tolerance_seconds)
    fail(
        "body evaluation: the motion lasts {:.3f} s and the speech {:.3f} s (more than {} s apart)",
        clip_duration, speech.duration, o.duration_tolerance_seconds);
  const double needed = 2.0 * (o.min_shift_seconds + o.shift_step_seconds);
  if (speech.duration < needed)
    fail(
        "body evaluation: speech of {:.3f} s is too short for the shifted-onset z-score (needs at "
        "least {:.3f} s: 2 x (min_shift_seconds + shift_step_seconds))",
        speech.duration, needed);
  if (speech.onsets.empty()) fail("body evaluation: the speech has no onsets");
  for (std::size_t i = 0; i < speech.onsets.size(); ++i) {
    const double t = speech.onsets[i];
    if (!std::isfinite(t) || t < 0.0 || t > speech.duration + kTimeEpsilon)
      fail("body evaluation: speech onset {} at {} s is outside [0, {}] s", i, t, speech.duration);
  }
  if (!std::isfinite(speech.envelope_rate) || speech.envelope_rate <= 0.0)
    fail("body evaluation: envelope rate {} is not positive", speech.envelope_rate);
  if (speech.envelope.empty()) fail("body evaluation: the speech envelope is empty");
  const double envelope_seconds =
      static_cast<double>(speech.envelope.size()) / speech.envelope_rate;
  if (std::abs(envelope_seconds - speech.duration) > o.duration_tolerance_seconds)
    fail(
        "body evaluation: the envelope covers {:.3f} s ({} frames at {} per second), the speech "
        "lasts {:.3f} s",
        envelope_seconds, speech.envelope.size(), speech.envelope_rate, speech.duration);
  for (std::size_t i = 0; i < speech.envelope.size(); ++i)
    if (!std::isfinite(speech.envelope[i]))
      fail("body evaluation: speech envelope frame {} is not finite", i);
}

BeatAlignment align_beats(const std::vector<int>& frames, double frame_rate,
                          const std::vector<double>& onsets, double duration,
                          const BodyEvalOptions& o) {
  BeatAlignment out;
  for (int f : frames) out.beat_times.push_back(f / frame_rate);
  const double sigma = o.beat_sigma_seconds;
  out.score = alignment_sorted(out.beat_times, onsets, sigma);
  out.score_over_onsets =
      out.beat_times.empty() ? 0.0 : alignment_sorted(onsets, out.beat_times, sigma);
  std::vector<double> scores;
  std::vector<double> shifted(onsets.size());
  for (int k = 0;; ++k) {
    const double shift = o.min_shift_seconds + k * o.shift_step_seconds;
    if (shift > duration - o.min_shift_seconds + kTimeEpsilon) break;
    for (std::size_t i = 0; i < onsets.size(); ++i)
      shifted[i] = std::fmod(onsets[i] + shift, duration);
    std::sort(shifted.begin(), shifted.end());
    scores.push_back(alignment_sorted(out.beat_times, shifted, sigma));
  }
  out.shifts = static_cast<int>(scores.size());
  double mean = 0.0;
  for (double s : scores) mean += s;
  out.shifted_mean = mean / static_cast<double>(scores.size());
  out.shifted_std = standard_deviation(scores);
  out.z_score = out.shifted_std > 0.0 ? (out.score - out.shifted_mean) / out.shifted_std : 0.0;
  return out;
}

// The envelope at the clip's frame times (linear interpolation, clamped at its ends).
std::vector<double> envelope_at_frames(const SpeechRhythm& speech, int frames, double frame_rate) {
  std::vector<double> out(u(frames));
  const int last = static_cast<int>(speech.envelope.size()) - 1;
  for (int f = 0; f < frames; ++f) {
    const double x =
        std::clamp(f / frame_rate * speech.envelope_rate, 0.0, static_cast<double>(last));
    const int i = std::min(static_cast<int>(x), last);
    const int j = std::min(i + 1, last);
    const double t = x - i;
    out[u(f)] = (1.0 - t) * speech.envelope[u(i)] + t * speech.envelope[u(j)];
  }
  return out;
}

// smoothed_motion_strength on checked inputs.
std::vector<double> smoothed_strength(const Clip& clip, const motion::BoneMap& bones,
                                      const BodyEvalOptions& options) {
  const std::vector<double> strength = motion::motion_strength(
      clip, bones, {motion::TrajectorySpace::heading, options.up.normalized(), true});
  return moving_average(strength, options.smooth_seconds, clip.frame_rate);
}

std::vector<int> salient_joints(const motion::BoneMap& bones) {
  std::vector<int> joints;
  for (Bone bone : motion::salient_bones()) joints.push_back(bones.require(bone));
  return joints;
}

// Per step from frame f - 1 to f (entry f; entry 0 is false): whether both wrists moved slower
// than still_speed_cm_per_s relative to the hips (their step minus the hips'), so a sway of the
// whole body is no motion. What "still" means for stillness while speaking and rest at the ends.
std::vector<bool> hands_still_steps(const Clip& clip, const motion::BoneMap& bones,
                                    const BodyEvalOptions& o) {
  const double units = units_per_metre(clip, bones, o);
  const std::vector<int> joints = {bones.require(Bone::hips), bones.require(Bone::left_hand),
                                   bones.require(Bone::right_hand)};
  const motion::JointTrajectories where = motion::joint_positions(clip, joints);
  const double limit = o.still_speed_cm_per_s / kCentimetresPerMetre * units / clip.frame_rate;
  std::vector<bool> still(u(clip.frame_count()), false);
  for (int f = 1; f < clip.frame_count(); ++f) {
    const Vec3 hips_step = where.at(f, 0) - where.at(f - 1, 0);
    bool quiet = true;
    for (int k = 1; k <= 2; ++k)
      quiet = quiet && (where.at(f, k) - where.at(f - 1, k) - hips_step).norm() < limit;
    still[u(f)] = quiet;
  }
  return still;
}

// The maxima among `beats` that are strokes: from the strength minimum before the beat to the one
// after it, some salient joint gets at least the stroke threshold away from where it was at the
// first (BodyEvalOptions::min_stroke_cm and min_stroke_range_fraction).
std::vector<int> strokes_only(const std::vector<int>& beats, const std::vector<double>& strength,
                              const Clip& clip, const motion::BoneMap& bones,
                              const BodyEvalOptions& o) {
  if (beats.empty()) return beats;
  const double units = units_per_metre(clip, bones, o);
  const std::vector<int> joints = salient_joints(bones);
  motion::JointTrajectories where = motion::joint_positions(
      clip, joints, {motion::TrajectorySpace::heading, o.up.normalized()}, &bones);
  const int n = clip.frame_count();
  // Positions smoothed as the strength is, so a frame's noise is no stroke.
  for (int k = 0; k < where.joint_count(); ++k)
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<double> values(u(n));
      for (int f = 0; f < n; ++f) values[u(f)] = where.at(f, k)[axis];
      values = moving_average(values, o.smooth_seconds, clip.frame_rate);
      for (int f = 0; f < n; ++f)
        where.values[u(f) * joints.size() + u(k)][axis] = values[u(f)];
    }
  // The motion's own range: the largest 5-95th percentile extent of a salient joint.
  double range = 0.0;
  for (int k = 0; k < where.joint_count(); ++k) {
    Vec3 extent;
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<double> values(u(n));
      for (int f = 0; f < n; ++f) values[u(f)] = where.at(f, k)[axis];
      extent[axis] = percentile(values, 95.0) - percentile(values, 5.0);
    }
    range = std::max(range, extent.norm());
  }
  const double threshold =
      std::max(o.min_stroke_cm / kCentimetresPerMetre * units, o.min_stroke_range_fraction * range);
  std::vector<int> out;
  for (int beat : beats) {
    int from = beat, to = beat;
    while (from > 0 && strength[u(from - 1)] <= strength[u(from)]) --from;
    while (to + 1 < n && strength[u(to + 1)] <= strength[u(to)]) ++to;
    double reach = 0.0;
    for (int f = from; f <= to; ++f)
      for (int k = 0; k < where.joint_count(); ++k)
        reach = std::max(reach, (where.at(f, k) - where.at(from, k)).norm());
    if (reach >= threshold) out.push_back(beat);
  }
  return out;
}

constexpr double kReferenceFps = 30.0;
constexpr double kTopPercentile = 99.9;
constexpr double kDegreesPerRadian = 57.29577951308232;

}  // namespace

double beat_alignment_score(std::span<const double> beats, std::span<const double> targets,
                            double sigma) {
  if (targets.empty()) fail("beat alignment: no target times to align with");
  if (!std::isfinite(sigma) || sigma <= 0.0)
    fail("beat alignment: sigma {} is not positive", sigma);
  std::vector<double> sorted(targets.begin(), targets.end());
  std::sort(sorted.begin(), sorted.end());
  return alignment_sorted(beats, sorted, sigma);
}

std::vector<double> smoothed_motion_strength(const Clip& clip, const motion::BoneMap& bones,
                                             const BodyEvalOptions& options) {
  check_options(options);
  check_clip(clip, "the motion", 1);
  return smoothed_strength(clip, bones, options);
}

std::vector<int> find_beats(std::span<const double> curve, double frame_rate, bool minima,
                            const BodyEvalOptions& options) {
  check_options(options);
  if (!std::isfinite(frame_rate) || frame_rate <= 0.0)
    fail("find_beats: frame rate {} is not positive", frame_rate);
  for (std::size_t i = 0; i < curve.size(); ++i)
    if (!std::isfinite(curve[i])) fail("find_beats: curve value {} is not finite", i);
  std::vector<int> beats;
  const int n = static_cast<int>(curve.size());
  if (n < 3) return beats;
  const double sign = minima ? -1.0 : 1.0;
  const auto v = [&](int i) { return sign * curve[u(i)]; };
  const int window = std::max(1, frames_of(options.beat_window_seconds, frame_rate));
  const double min_prominence = options.min_prominence * standard_deviation(curve);
  for (int f = 1; f + 1 < n; ++f) {
    // The extreme of its window; on a plateau, its first frame.
    bool extreme = true;
    for (int g = std::max(0, f - window); g <= std::min(n - 1, f + window) && extreme; ++g)
      extreme = g < f ? v(g) < v(f) : v(g) <= v(f);
    if (!extreme) continue;
    // Prominence: the height above the higher of the two lowest points reached before the curve
    // climbs above this value on either side (or ends).
    double left = v(f), right = v(f);
    for (int g = f - 1; g >= 0 && v(g) <= v(f); --g) left = std::min(left, v(g));
    for (int g = f + 1; g < n && v(g) <= v(f); ++g) right = std::min(right, v(g));
    const double prominence = v(f) - std::max(left, right);
    if (prominence > 0.0 && prominence >= min_prominence) beats.push_back(f);
  }
  return beats;
}

RhythmScores rhythm_alignment(const Clip& clip, const motion::BoneMap& bones,
                              const SpeechRhythm& speech, const BodyEvalOptions& options) {
  check_options(options);
  const double fps = clip.frame_rate;
  const int min_frames = 2 * std::max(1, frames_of(options.beat_window_seconds, fps)) + 1;
  check_clip(clip, "the motion", min_frames);
  check_speech(speech, clip.duration(), options);
  const std::vector<double> strength = smoothed_strength(clip, bones, options);
  std::vector<double> onsets = speech.onsets;
  std::sort(onsets.begin(), onsets.end());

  RhythmScores out;
  out.maxima = align_beats(
      strokes_only(find_beats(strength, fps, false, options), strength, clip, bones, options), fps,
      onsets, speech.duration, options);
  out.minima =
      align_beats(find_beats(strength, fps, true, options), fps, onsets, speech.duration, options);
  out.motion_beats = static_cast<int>(out.maxima.beat_times.size());
  out.speech_onsets = static_cast<int>(onsets.size());

  const int n = clip.frame_count();
  const std::vector<double> envelope =
      moving_average(envelope_at_frames(speech, n, fps), options.smooth_seconds, fps);
  const int max_lag =
      std::min(static_cast<int>(std::floor(options.max_lag_seconds * fps + kTimeEpsilon)), n - 2);
  // Lags by increasing |lag|, so a tie keeps the smaller one. Positive lag: strength at f + lag
  // against the envelope at f.
  out.envelope_correlation = -2.0;
  for (int step = 0; step <= 2 * max_lag; ++step) {
    const int lag = step % 2 == 0 ? step / 2 : -(step + 1) / 2;
    const int count = n - std::abs(lag);
    const double r = lag >= 0 ? pearson(strength, lag, envelope, 0, count)
                              : pearson(strength, 0, envelope, -lag, count);
    if (lag == 0) out.envelope_correlation_at_zero = r;
    if (r > out.envelope_correlation) {
      out.envelope_correlation = r;
      out.best_lag_seconds = lag / fps;
    }
  }
  return out;
}

std::vector<PerformedGesture> performed_gestures(const MotionDatabase& db,
                                                 const RetrievalPlan& plan) {
  std::vector<PerformedGesture> out;
  for (std::size_t i = 0; i < plan.nodes.size(); ++i) {
    const PlannedNode& p = plan.nodes[i];
    if (p.node < 0 || p.node >= static_cast<int>(db.nodes.size()))
      fail("body evaluation: plan slot {} names node {}, the database has {}", i, p.node,
           db.nodes.size());
    if (!std::isfinite(p.start_seconds) || !std::isfinite(p.warp) || p.warp <= 0.0)
      fail("body evaluation: plan slot {} has start {} s and warp {}", i, p.start_seconds, p.warp);
    const MotionNode& node = db.nodes[u(p.node)];
    if (!node.kind || node.stroke_frame >= p.node_frames) continue;
    out.push_back({*node.kind, planned_time(db, p, node.stroke_frame)});
  }
  return out;
}

std::vector<double> join_times(const MotionDatabase& db, const RetrievalPlan& plan) {
  std::vector<double> joins;
  for (std::size_t i = 1; i < plan.nodes.size(); ++i) {
    const PlannedNode& before = plan.nodes[i - 1];
    const PlannedNode& now = plan.nodes[i];
    if (before.node < 0 || now.node < 0 || before.node >= static_cast<int>(db.nodes.size()) ||
        now.node >= static_cast<int>(db.nodes.size()))
      fail("body evaluation: planned node {} is outside the database ({} nodes)",
           std::max(before.node, now.node), db.nodes.size());
    const MotionNode& a = db.nodes[static_cast<std::size_t>(before.node)];
    const MotionNode& b = db.nodes[static_cast<std::size_t>(now.node)];
    const bool continues = a.take == b.take && a.first_frame + before.node_frames == b.first_frame;
    if (!continues) joins.push_back(now.start_seconds);
  }
  // Where the motion calmed in a pause resumes (synthesis blends the lag away there).
  for (const Pause& pause : plan.pauses)
    if (pause.end_seconds < plan.duration_seconds) joins.push_back(pause.end_seconds);
  std::sort(joins.begin(), joins.end());
  joins.erase(std::unique(joins.begin(), joins.end()), joins.end());
  return joins;
}

SemanticCoverage semantic_coverage(std::span<const SemanticCue> tags,
                                   std::span<const PerformedGesture> gestures,
                                   const BodyEvalOptions& options) {
  check_options(options);
  for (std::size_t i = 0; i < tags.size(); ++i)
    if (!std::isfinite(tags[i].stroke_time))
      fail("body evaluation: semantic tag {} has a non-finite stroke time", i);
  for (std::size_t i = 0; i < gestures.size(); ++i)
    if (!std::isfinite(gestures[i].stroke_time))
      fail("body evaluation: performed gesture {} has a non-finite stroke time", i);
  SemanticCoverage out;
  out.tags = static_cast<int>(tags.size());
  for (const SemanticCue& tag : tags) {
    const bool covered =
        std::any_of(gestures.begin(), gestures.end(), [&](const PerformedGesture& g) {
          return g.kind == tag.kind && std::abs(g.stroke_time - tag.stroke_time) <=
                                           options.stroke_tolerance_seconds + kTimeEpsilon;
        });
    out.tag_covered.push_back(covered);
    out.covered += covered ? 1 : 0;
  }
  if (out.tags > 0) out.fraction = static_cast<double>(out.covered) / out.tags;
  return out;
}

RoughnessScores transition_roughness(const Clip& clip, const motion::BoneMap& bones,
                                     std::span<const double> joins,
                                     const BodyEvalOptions& options) {
  check_options(options);
  check_clip(clip, "the motion", 2 * kJerkStencilReach + 1);
  const double fps = clip.frame_rate;
  const int n = clip.frame_count();
  std::vector<int> join_frames;
  for (std::size_t i = 0; i < joins.size(); ++i) {
    const double t = joins[i];
    const int frame = std::isfinite(t) ? static_cast<int>(std::ceil(t * fps - kTimeEpsilon)) : -1;
    if (frame < 1 || frame > n - 1)
      fail("body evaluation: join {} at {} s is not inside the motion (0, {:.3f}) s", i, t,
           clip.duration());
    join_frames.push_back(frame);
  }
  RoughnessScores out;
  if (join_frames.empty()) return out;

  const std::vector<int> joints = salient_joints(bones);
  const motion::JointTrajectories where = motion::joint_positions(clip, joints);
  const double scale = fps * fps * fps / (2.0 * motion::leg_length(clip.skeleton, bones));
  // Jerk per frame (the largest over the salient joints); frames too near the ends have none.
  const int first = kJerkStencilReach, last = n - 1 - kJerkStencilReach;
  std::vector<double> jerk(u(n), 0.0);
  for (int f = first; f <= last; ++f)
    for (int k = 0; k < where.joint_count(); ++k) {
      const Vec3 third = where.at(f + 2, k) - 2.0 * where.at(f + 1, k) + 2.0 * where.at(f - 1, k) -
                         where.at(f - 2, k);
      jerk[u(f)] = std::max(jerk[u(f)], third.norm() * scale);
    }

  const int window = options.join_window_frames;
  std::vector<double> inside;
  for (int f = first; f <= last; ++f) {
    const bool far = std::all_of(join_frames.begin(), join_frames.end(), [&](int j) {
      return std::abs(f - j) > window + kJerkStencilReach;
    });
    if (far) inside.push_back(jerk[u(f)]);
  }
  if (inside.empty())
    fail(
        "body evaluation: no frame of the motion ({} frames) is more than {} frames from every "
        "join: the clip is too short or the joins too dense for the roughness",
        n, window + kJerkStencilReach);
  out.inside_percentile_jerk = percentile(inside, options.jerk_percentile);
  const double denominator = std::max(out.inside_percentile_jerk, kJerkFloor);
  double ratio_sum = 0.0;
  for (int j : join_frames) {
    int lo = std::max(first, j - window), hi = std::min(last, j + window);
    if (lo > hi) lo = hi = std::clamp(j, first, last);
    double peak = 0.0;
    for (int f = lo; f <= hi; ++f) peak = std::max(peak, jerk[u(f)]);
    out.peak_join_jerk = std::max(out.peak_join_jerk, peak);
    out.join_ratios.push_back(peak / denominator);
    ratio_sum += peak / denominator;
  }
  out.joins = static_cast<int>(join_frames.size());
  out.roughness = out.peak_join_jerk / denominator;
  out.mean_join_ratio = ratio_sum / out.joins;
  return out;
}

FootSkating foot_skating(const Clip& clip, const motion::BoneMap& bones,
                         const BodyEvalOptions& options) {
  check_options(options);
  check_clip(clip, "the motion", 2);
  const double units = units_per_metre(clip, bones, options);
  const Vec3 up = options.up.normalized();
  const std::vector<int> feet = {bones.require(Bone::left_foot), bones.require(Bone::right_foot)};
  const motion::JointTrajectories where = motion::joint_positions(clip, feet);
  const int n = clip.frame_count();

  double floor = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 2; ++k) {
    std::vector<double> heights(u(n));
    for (int f = 0; f < n; ++f) heights[u(f)] = where.at(f, k).dot(up);
    floor = std::min(floor, percentile(heights, kFloorPercentile));
  }
  const double threshold = options.contact_height_metres * units;
  const auto near_floor = [&](int f, int k) {
    return std::abs(where.at(f, k).dot(up) - floor) <= threshold;
  };
  std::vector<double> speeds;
  for (int f = 1; f < n; ++f)
    for (int k = 0; k < 2; ++k) {
      if (!near_floor(f, k) || !near_floor(f - 1, k)) continue;
      const Vec3 step = where.at(f, k) - where.at(f - 1, k);
      const Vec3 horizontal = step - up * step.dot(up);
      speeds.push_back(horizontal.norm() * clip.frame_rate / units * kCentimetresPerMetre);
    }

  FootSkating out;
  out.floor_height_cm = floor / units * kCentimetresPerMetre;
  out.contact_frames = static_cast<int>(speeds.size());
  out.contact_fraction = static_cast<double>(speeds.size()) / (2.0 * (n - 1));
  if (!speeds.empty()) {
    double sum = 0.0;
    for (double s : speeds) sum += s;
    out.mean_speed_cm_per_s = sum / static_cast<double>(speeds.size());
    out.p95_speed_cm_per_s = percentile(speeds, kSkatingPercentile);
  }
  return out;
}

StillWhileSpeaking still_while_speaking(const Clip& clip, const motion::BoneMap& bones,
                                        const SpeechRhythm& speech,
                                        const BodyEvalOptions& options) {
  check_options(options);
  check_clip(clip, "the motion", 2);
  check_speech(speech, clip.duration(), options);
  const std::vector<bool> hands_still = hands_still_steps(clip, bones, options);
  const int n = clip.frame_count();

  // Speaking: the envelope above its voice level, pauses shorter than the gap filled in.
  const std::vector<double> envelope = envelope_at_frames(speech, n, clip.frame_rate);
  const double voice = options.voice_fraction * percentile(envelope, 95.0);
  const int reach = static_cast<int>(std::lround(0.5 * options.speaking_gap_seconds * clip.frame_rate));
  std::vector<bool> voiced(u(n)), speaking(u(n), false);
  for (int f = 0; f < n; ++f) voiced[u(f)] = envelope[u(f)] > voice;
  for (int f = 0; f < n; ++f)
    if (voiced[u(f)])
      for (int g = std::max(0, f - reach); g <= std::min(n - 1, f + reach); ++g) speaking[u(g)] = true;

  StillWhileSpeaking out;
  int spoken = 0, still = 0, run = 0;
  for (int f = 1; f < n; ++f) {
    const bool quiet = hands_still[u(f)];
    if (!speaking[u(f)]) {
      run = 0;
      continue;
    }
    ++spoken;
    still += quiet;
    run = quiet ? run + 1 : 0;
    if (quiet && run / clip.frame_rate > out.longest_seconds) {
      out.longest_seconds = run / clip.frame_rate;
      out.longest_start = (f - run + 1) / clip.frame_rate;
    }
    if (quiet && run == static_cast<int>(std::floor(options.frozen_seconds * clip.frame_rate)) + 1)
      ++out.frozen_stretches;
  }
  out.speaking_seconds = spoken / clip.frame_rate;
  out.still_fraction = spoken > 0 ? static_cast<double>(still) / spoken : 0.0;
  return out;
}

DiversityScores diversity(const Clip& a, const Clip& b, const motion::BoneMap& bones,
                          const BodyEvalOptions& options) {
  check_options(options);
  check_clip(a, "the first motion", 1);
  check_clip(b, "the second motion", 1);
  if (a.skeleton.size() != b.skeleton.size())
    fail("body evaluation: the two motions have different skeletons ({} and {} joints)",
         a.skeleton.size(), b.skeleton.size());
  for (int j = 0; j < a.skeleton.size(); ++j)
    if (a.skeleton.joint(j).name != b.skeleton.joint(j).name)
      fail("body evaluation: the two motions have different skeletons (joint {} is '{}' and '{}')",
           j, a.skeleton.joint(j).name, b.skeleton.joint(j).name);
  if (a.frame_count() != b.frame_count())
    fail("body evaluation: the two motions have {} and {} frames, diversity needs equal lengths",
         a.frame_count(), b.frame_count());
  if (a.frame_rate != b.frame_rate)
    fail("body evaluation: the two motions run at {} and {} frames per second", a.frame_rate,
         b.frame_rate);
  const double units = units_per_metre(a, bones, options);
  const std::vector<int> joints = salient_joints(bones);
  const motion::TrajectoryOptions heading{motion::TrajectorySpace::heading,
                                          options.up.normalized()};
  const motion::JointTrajectories pa = motion::joint_positions(a, joints, heading, &bones);
  const motion::JointTrajectories pb = motion::joint_positions(b, joints, heading, &bones);
  double sum = 0.0;
  for (int f = 0; f < pa.frame_count; ++f)
    for (int k = 0; k < pa.joint_count(); ++k) sum += (pa.at(f, k) - pb.at(f, k)).norm();
  const double mean = sum / (static_cast<double>(pa.frame_count) * pa.joint_count());
  return {mean / units * kCentimetresPerMetre, mean / motion::leg_length(a.skeleton, bones)};
}

AngularMotion angular_motion(const Clip& clip, const motion::BoneMap& bones,
                             const BodyEvalOptions& options) {
  check_options(options);
  check_clip(clip, "the motion", 3);
  struct Group {
    const char* name;
    Bone left, right;
  };
  const Group groups[] = {{"shoulder", Bone::left_shoulder, Bone::right_shoulder},
                          {"upper_arm", Bone::left_upper_arm, Bone::right_upper_arm},
                          {"forearm", Bone::left_lower_arm, Bone::right_lower_arm},
                          {"hand", Bone::left_hand, Bone::right_hand}};
  const int hips = bones.require(Bone::hips);
  const int n = clip.frame_count();
  const double fps = clip.frame_rate;
  // Orientation of every joint relative to the hips, per frame.
  std::vector<std::vector<motion::Quat>> relative(u(n));
  std::vector<motion::Transform> world;
  for (int f = 0; f < n; ++f) {
    motion::forward_kinematics(clip.skeleton, clip.frames[u(f)], world);
    const motion::Quat to_hips = world[u(hips)].rotation.conjugate();
    relative[u(f)].reserve(world.size());
    for (const auto& t : world) relative[u(f)].push_back((to_hips * t.rotation).normalized());
  }
  const double speed_scale = fps / kReferenceFps * kDegreesPerRadian;
  const double acceleration_scale = fps * fps / (kReferenceFps * kReferenceFps) * kDegreesPerRadian;
  AngularMotion out;
  for (const Group& group : groups) {
    std::vector<int> joints;
    for (Bone bone : {group.left, group.right})
      if (auto joint = bones.find(bone)) joints.push_back(*joint);
    if (joints.empty()) continue;
    JointGroupTurning g;
    g.group = group.name;
    std::vector<double> speeds, accelerations;
    for (int joint : joints) {
      Vec3 previous = Vec3::Zero();
      for (int f = 1; f < n; ++f) {
        // Angular velocity in radians per frame (the hips' frame).
        const Vec3 omega =
            motion::angular_velocity(relative[u(f - 1)][u(joint)], relative[u(f)][u(joint)], 1.0);
        const double speed = omega.norm() * speed_scale;
        speeds.push_back(speed);
        if (speed > g.max_speed) {
          g.max_speed = speed;
          g.max_speed_time = f / fps;
          g.max_speed_joint = clip.skeleton.joint(joint).name;
        }
        if (f >= 2) {
          const double acceleration = (omega - previous).norm() * acceleration_scale;
          accelerations.push_back(acceleration);
          if (acceleration > g.max_acceleration) {
            g.max_acceleration = acceleration;
            g.max_acceleration_time = f / fps;
            g.max_acceleration_joint = clip.skeleton.joint(joint).name;
          }
        }
        previous = omega;
      }
    }
    g.p999_speed = percentile(speeds, kTopPercentile);
    g.p999_acceleration = percentile(accelerations, kTopPercentile);
    out.max_speed = std::max(out.max_speed, g.max_speed);
    out.max_acceleration = std::max(out.max_acceleration, g.max_acceleration);
    out.groups.push_back(std::move(g));
  }
  if (out.groups.empty()) fail("body evaluation: the skeleton has no mapped arm bones");
  return out;
}

RestAtEnds rest_at_ends(const Clip& clip, const motion::BoneMap& bones,
                        const BodyEvalOptions& options) {
  check_options(options);
  check_clip(clip, "the motion", 2);
  const std::vector<bool> still = hands_still_steps(clip, bones, options);
  const std::vector<int> joints = {bones.require(Bone::hips), bones.require(Bone::neck),
                                   bones.require(Bone::left_hand), bones.require(Bone::right_hand)};
  const motion::JointTrajectories where = motion::joint_positions(clip, joints);
  const Vec3 up = options.up.normalized();
  const int n = clip.frame_count();
  const auto height = [&](int f) {
    const double hips = where.at(f, 0).dot(up), neck = where.at(f, 1).dot(up);
    const double hand = std::max(where.at(f, 2).dot(up), where.at(f, 3).dot(up));
    return neck > hips ? (hand - hips) / (neck - hips) : 0.0;
  };
  RestAtEnds out;
  int f = 1;
  while (f < n && still[u(f)]) ++f;
  out.start_still_seconds = (f - 1) / clip.frame_rate;
  f = n - 2;
  while (f >= 0 && still[u(f + 1)]) --f;
  out.end_still_seconds = (n - 2 - f) / clip.frame_rate;
  out.start_hand_height = height(0);
  out.end_hand_height = height(n - 1);
  const double needed = options.rest_seconds - kTimeEpsilon;
  out.starts_at_rest =
      out.start_still_seconds >= needed && out.start_hand_height <= options.rest_height;
  out.ends_at_rest = out.end_still_seconds >= needed && out.end_hand_height <= options.rest_height;
  return out;
}

double guess_units_per_metre(const motion::Skeleton& skeleton, const motion::BoneMap& bones) {
  const double leg = motion::leg_length(skeleton, bones);
  if (leg >= kMinLegMetres && leg <= kMaxLegMetres) return 1.0;
  if (leg >= kMinLegCentimetres && leg <= kMaxLegCentimetres) return kCentimetresPerMetre;
  fail(
      "body evaluation: leg length (hip to ankle) {:.4g} units is neither metres ({}-{}) nor "
      "centimetres ({}-{}): give the length unit explicitly (units per metre)",
      leg, kMinLegMetres, kMaxLegMetres, kMinLegCentimetres, kMaxLegCentimetres);
}

}  // namespace orate::body
