#include "orate/face/upper_face.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "face_random.hpp"
#include "orate/core/error.hpp"
#include "pitch.hpp"

namespace orate::face {

namespace {

// Names the stage in option errors.
constexpr const char* kWhat = "upper face";

using detail::semitones;
using detail::smoothstep;

constexpr std::uint64_t kSalt = 0x55505045u;  // "UPPE"

constexpr std::array<BlendShape, 11> kUpperChannels = {
    BlendShape::browDownLeft,    BlendShape::browDownRight,    BlendShape::browInnerUp,
    BlendShape::browOuterUpLeft, BlendShape::browOuterUpRight, BlendShape::eyeSquintLeft,
    BlendShape::eyeSquintRight,  BlendShape::eyeWideLeft,      BlendShape::eyeWideRight,
    BlendShape::cheekSquintLeft, BlendShape::cheekSquintRight,
};

// Brows rise over about 120 ms to peak just before the pitch peak (facial gestures lead the
// voice slightly) and relax over a few hundred ms.
constexpr double kRiseSeconds = 0.12;
constexpr double kPeakLeadSeconds = 0.03;
constexpr double kPeakHoldSeconds = 0.05;
// A phrase gets one raise per this much speech at most, besides emphasised words.
constexpr double kSecondsPerRaise = 1.2;
// Accents weaker than this (after the pitch weighting) never raise the brows.
constexpr double kMinProminence = 0.3;
// Pitch: semitones below the speaker's median where lowering starts, and the span to full.
constexpr double kLowPitchSemitones = 2.0, kLowPitchSpan = 6.0;
// A phrase-final fall steeper than this (semitones per second over its last 300 ms) lowers.
constexpr double kFallWindowSeconds = 0.3, kFallSemitonesPerSecond = 4.0, kFullFall = 15.0;
// Intentions fade in and out over this much around their span.
constexpr double kIntentionRampSeconds = 0.3;
constexpr double kLoweringSmoothingSeconds = 0.08;

struct Pulse {
  Seconds peak;
  double decay;  // seconds
  double value(Seconds t) const {
    if (t <= peak - kRiseSeconds) return 0.0;
    if (t < peak) return smoothstep((t - (peak - kRiseSeconds)) / kRiseSeconds);
    if (t <= peak + kPeakHoldSeconds) return 1.0;
    return 1.0 - smoothstep((t - peak - kPeakHoldSeconds) / decay);
  }
  Seconds end() const { return peak + kPeakHoldSeconds + decay; }
};

// Per sentence: how this sentence moves.
struct Style {
  double gain = 1.0;
  double side = 1.0;       // +1: the left brow leads, -1: the right
  double asymmetry = 0.0;  // share
  double decay = 0.35;     // seconds
  double drift_hz = 0.25, drift_phase = 0.0;
};

double intention_at(const FaceCues& cues, std::string_view group, Seconds t) {
  double best = 0.0;
  for (const auto& cue : cues.intentions) {
    if (cue.group != group) continue;
    double in = smoothstep((t - (cue.start - kIntentionRampSeconds)) / kIntentionRampSeconds);
    double out = 1.0 - smoothstep((t - cue.end) / kIntentionRampSeconds);
    best = std::max(best, cue.intensity * std::min(in, out));
  }
  return best;
}

int feature_frame(const audio::Features& features, Seconds t) {
  if (features.frame_count == 0) return -1;
  return std::clamp(static_cast<int>(std::lround((t - features.start_time) * features.fps)), 0,
                    features.frame_count - 1);
}

// Highest pitch within +-60 ms of t (semitones), or 0 when unvoiced there.
double pitch_near(const audio::Features& features, const std::vector<double>& st, Seconds t) {
  double best = -1e9;
  const int reach = static_cast<int>(std::ceil(0.06 * features.fps));
  const int centre = feature_frame(features, t);
  if (centre < 0) return 0.0;
  for (int i = std::max(0, centre - reach); i <= std::min(features.frame_count - 1, centre + reach);
       ++i)
    if (!std::isnan(st[i])) best = std::max(best, st[i]);
  return best > -1e9 ? best : 0.0;
}

}  // namespace

std::span<const BlendShape> upper_face_channels() {
  return kUpperChannels;
}

ProsodyUpperFace::ProsodyUpperFace(const ProsodyUpperFaceOptions& options) : options_(options) {
  check_option(kWhat, "raise_gain", options.raise_gain, 0, 1);
  check_option(kWhat, "emphasis_gain", options.emphasis_gain, 0, 1);
  check_option(kWhat, "raise_probability", options.raise_probability, 0, 1);
  check_option(kWhat, "raise_spacing_seconds", options.raise_spacing_seconds, 0.2, 5);
  check_option(kWhat, "lowering_gain", options.lowering_gain, 0, 1);
  check_option(kWhat, "negative_lowering", options.negative_lowering, 0, 1);
  check_option(kWhat, "squint_gain", options.squint_gain, 0, 1);
  check_option(kWhat, "asymmetry", options.asymmetry, 0, 0.5);
  check_option(kWhat, "variation", options.variation, 0, 0.5);
  check_option(kWhat, "drift", options.drift, 0, 0.2);
}

FaceTrack ProsodyUpperFace::animate(const UpperFaceInput& input) const {
  const auto& o = options_;
  const auto& grid = input.grid;
  const auto& features = input.features;
  const auto& cues = input.cues;
  FaceTrack out = FaceTrack::neutral(grid.fps, grid.frame_count, false, grid.start_time);
  if (grid.frame_count == 0) return out;
  detail::Random random(input.seed, kSalt);
  const auto st = semitones(features);

  // One style per sentence, drawn in order.
  std::size_t sentence_count = 0;
  for (const auto& p : cues.phrases) sentence_count = std::max(sentence_count, p.sentence + 1);
  std::vector<Style> styles(sentence_count);
  for (auto& s : styles) {
    s.gain = random.uniform(1.0 - o.variation, 1.0 + o.variation);
    s.side = random.chance(0.5) ? 1.0 : -1.0;
    s.asymmetry = random.uniform(0.3, 1.0) * o.asymmetry;
    s.decay = random.uniform(0.25, 0.45);
    s.drift_hz = random.uniform(0.15, 0.4);
    s.drift_phase = random.uniform(0.0, 2.0 * std::numbers::pi);
  }

  // Raises: per phrase, emphasised words first, then the most prominent accents, spaced.
  struct Raise {
    Pulse pulse;
    double amplitude;
    double outer_jitter;  // per-event left/right wobble
    double side_delay;    // seconds the trailing brow lags
    std::size_t sentence;
  };
  std::vector<Raise> raises;
  for (const auto& phrase : cues.phrases) {
    const auto& style = styles[phrase.sentence];
    std::vector<std::pair<double, Seconds>> candidates;  // prominence, time
    for (const auto& accent : features.accents) {
      if (accent.time < phrase.start || accent.time > phrase.end) continue;
      double pitch = pitch_near(features, st, accent.time);
      double prominence = accent.strength * std::clamp(0.6 + 0.1 * pitch, 0.3, 1.3);
      if (prominence >= kMinProminence) candidates.emplace_back(prominence, accent.time);
    }
    std::sort(candidates.begin(), candidates.end(), std::greater<>());
    std::vector<Seconds> taken;
    auto spaced = [&](Seconds t) {
      return std::all_of(taken.begin(), taken.end(),
                         [&](Seconds u) { return std::abs(u - t) >= o.raise_spacing_seconds; });
    };
    auto add = [&](Seconds t, double amplitude) {
      taken.push_back(t);
      raises.push_back({{t - kPeakLeadSeconds, style.decay * random.uniform(0.8, 1.25)},
                        amplitude * style.gain * random.uniform(0.8, 1.2),
                        random.uniform(-0.1, 0.1),
                        random.uniform(0.0, 0.03),
                        phrase.sentence});
    };
    for (Seconds t : cues.emphasis)
      if (t >= phrase.start && t <= phrase.end && spaced(t)) add(t, o.emphasis_gain);
    const auto budget = static_cast<std::size_t>(
        std::max(1.0, std::floor((phrase.end - phrase.start) / kSecondsPerRaise)));
    std::size_t used = 0;
    for (const auto& [prominence, t] : candidates) {
      if (used >= budget) break;
      // The phrase's most prominent accent always raises; the others by chance.
      if (!spaced(t) || (used > 0 && !random.chance(o.raise_probability))) continue;
      add(t, o.raise_gain * std::pow(std::min(prominence, 1.0), 0.8));
      ++used;
    }
  }

  // Lowering from pitch: low pitch while voiced, and phrase-final falls.
  std::vector<double> lowering(static_cast<std::size_t>(grid.frame_count), 0.0);
  for (int f = 0; f < grid.frame_count; ++f) {
    int i = feature_frame(features, grid.frame_time(f));
    if (i >= 0 && !std::isnan(st[i]))
      lowering[f] = std::clamp((-st[i] - kLowPitchSemitones) / kLowPitchSpan, 0.0, 1.0);
  }
  std::vector<Pulse> falls;
  std::vector<double> fall_depth;
  for (const auto& phrase : cues.phrases) {
    int a = feature_frame(features, phrase.end - kFallWindowSeconds);
    int b = feature_frame(features, phrase.end);
    double first = std::numeric_limits<double>::quiet_NaN(), last = first;
    Seconds first_t = 0, last_t = 0;
    for (int i = std::max(a, 0); i <= b && i >= 0; ++i) {
      if (std::isnan(st[i])) continue;
      if (std::isnan(first)) first = st[i], first_t = features.frame_time(i);
      last = st[i], last_t = features.frame_time(i);
    }
    if (std::isnan(first) || last_t - first_t < 0.1) continue;
    double slope = (last - first) / (last_t - first_t);
    if (slope < -kFallSemitonesPerSecond) {
      falls.push_back({last_t, styles[phrase.sentence].decay + 0.15});
      fall_depth.push_back(std::min(1.0, -slope / kFullFall));
    }
  }
  // Gaussian smoothing of the low-pitch curve, so lowering follows the contour, not its frames.
  {
    const double sigma = kLoweringSmoothingSeconds * grid.fps;
    const int reach = static_cast<int>(std::ceil(3 * sigma));
    std::vector<double> smooth(lowering.size(), 0.0);
    for (int f = 0; f < grid.frame_count; ++f) {
      double sum = 0, weight = 0;
      for (int k = std::max(0, f - reach); k <= std::min(grid.frame_count - 1, f + reach); ++k) {
        double w = std::exp(-0.5 * (k - f) * (k - f) / (sigma * sigma));
        sum += w * lowering[k];
        weight += w;
      }
      smooth[f] = sum / weight;
    }
    lowering = std::move(smooth);
  }

  auto sentence_at = [&](Seconds t) -> const PhraseCue* {
    for (const auto& p : cues.phrases)
      if (t >= p.start - 0.3 && t <= p.end + 0.3) return &p;
    return nullptr;
  };
  for (int f = 0; f < grid.frame_count; ++f) {
    const Seconds t = grid.frame_time(f);
    const double anger = std::max(intention_at(cues, "anger", t), intention_at(cues, "disgust", t));
    const double sad = std::max(intention_at(cues, "sadness", t), intention_at(cues, "fear", t));
    const double alarm = std::max(intention_at(cues, "surprise", t), intention_at(cues, "fear", t));
    const double happy = intention_at(cues, "happiness", t);
    double inner = 0, outer_l = 0, outer_r = 0, down_l = 0, down_r = 0, wide = 0, beat = 0;
    for (const auto& r : raises) {
      if (t < r.pulse.peak - kRiseSeconds - 0.05 || t > r.pulse.end() + 0.05) continue;
      const auto& style = styles[r.sentence];
      const double lead = r.amplitude * r.pulse.value(t);
      const double lag = r.amplitude * Pulse{r.pulse.peak + r.side_delay, r.pulse.decay}.value(t);
      const double lead_share = 1.0 + style.asymmetry + r.outer_jitter;
      const double lag_share = 1.0 - style.asymmetry - r.outer_jitter;
      double left = style.side > 0 ? lead * lead_share : lag * lag_share;
      double right = style.side > 0 ? lag * lag_share : lead * lead_share;
      const double raise_share = 1.0 - o.negative_lowering * anger;
      const double outer_share = raise_share * (1.0 - 0.6 * sad);
      inner = std::max(inner, lead * raise_share);
      outer_l = std::max(outer_l, 0.85 * left * outer_share);
      outer_r = std::max(outer_r, 0.85 * right * outer_share);
      down_l = std::max(down_l, o.negative_lowering * anger * left);
      down_r = std::max(down_r, o.negative_lowering * anger * right);
      wide = std::max(wide, 0.6 * alarm * lead);
      beat = std::max(beat, r.pulse.value(t));
    }
    double fall = 0.0;
    for (std::size_t k = 0; k < falls.size(); ++k)
      fall = std::max(fall, fall_depth[k] * falls[k].value(t));
    const double low = o.lowering_gain * std::max(lowering[f], fall);
    double drift = 0.0;
    if (const auto* phrase = sentence_at(t)) {
      const auto& style = styles[phrase->sentence];
      drift = o.drift * 0.5 *
              (1.0 + std::sin(2.0 * std::numbers::pi * style.drift_hz * t + style.drift_phase));
    }
    const double squint = o.squint_gain * happy * (0.75 + 0.25 * beat);
    auto put = [&](BlendShape shape, double value) {
      out.set(f, shape, static_cast<float>(std::clamp(value, 0.0, 1.0)));
    };
    put(BlendShape::browInnerUp, inner + drift);
    put(BlendShape::browOuterUpLeft, outer_l + 0.5 * drift);
    put(BlendShape::browOuterUpRight, outer_r + 0.5 * drift);
    put(BlendShape::browDownLeft, down_l + low);
    put(BlendShape::browDownRight, down_r + low);
    put(BlendShape::eyeWideLeft, wide);
    put(BlendShape::eyeWideRight, wide);
    put(BlendShape::eyeSquintLeft, squint);
    put(BlendShape::eyeSquintRight, squint);
    put(BlendShape::cheekSquintLeft, 0.6 * squint);
    put(BlendShape::cheekSquintRight, 0.6 * squint);
  }
  return out;
}

}  // namespace orate::face
