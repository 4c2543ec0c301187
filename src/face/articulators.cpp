#include "articulators.hpp"

#include <algorithm>
#include <cmath>

#include "orate/core/error.hpp"

namespace orate::face::detail {

namespace {

// The RMS floor below which a frame is digital silence, whatever the signal.
constexpr float kSilentRms = 1e-6f;
// Percentile of the speech frames' loudness taken as "loud".
constexpr double kReferencePercentile = 0.95;
// Closure parameter at which the lips touch (mouthClose reaches jawOpen), and below which the
// parameter maps to mouthClose unchanged.
constexpr float kLipContact = 0.85f, kLipApproach = 0.6f;

float clamp01(float x) { return std::clamp(x, 0.0f, 1.0f); }

void put(std::span<float> frame, BlendShape shape, float value) {
  frame[static_cast<std::size_t>(shape)] = clamp01(value);
}

}  // namespace

float smoothstep(float x) {
  x = clamp01(x);
  return x * x * (3.0f - 2.0f * x);
}

void write_arkit(const Articulation& a, float jaw_gain_value, float lip_strength,
                 std::span<float> frame) {
  using enum BlendShape;
  auto lips = [&](int k) { return clamp01(a[static_cast<std::size_t>(k)] * lip_strength); };
  float jaw = clamp01(a[kJaw] * jaw_gain_value);
  // Lips in contact stay in contact: the closure saturates before its parameter reaches 1
  // (unchanged up to kLipApproach, then steeper up to contact at kLipContact).
  float closure = clamp01(a[kClosure]);
  if (closure > kLipApproach)
    closure = std::min(1.0f, kLipApproach + (closure - kLipApproach) * (1.0f - kLipApproach) /
                                                 (kLipContact - kLipApproach));
  float open_lips = 1.0f - closure;
  float funnel = lips(kFunnel), pucker = lips(kPucker), spread = lips(kSpread);
  float tuck = lips(kTuck), part = lips(kPart), press = lips(kPress);

  put(frame, jawOpen, jaw);
  // ARKit's mouthClose closes the lips over an open jaw: the lips meet when it equals jawOpen.
  put(frame, mouthClose, closure * jaw);
  // Closed lips cannot form an open tube: the funnel turns into a pucker as they close.
  put(frame, mouthFunnel, funnel * open_lips);
  put(frame, mouthPucker, pucker + 0.5f * funnel * closure);
  // Spreading and protrusion pull the corners opposite ways.
  float corners = spread * (1.0f - 0.8f * std::max(pucker, funnel));
  put(frame, mouthStretchLeft, 0.5f * corners);
  put(frame, mouthStretchRight, 0.5f * corners);
  put(frame, mouthSmileLeft, 0.2f * corners);
  put(frame, mouthSmileRight, 0.2f * corners);
  put(frame, mouthPressLeft, press);
  put(frame, mouthPressRight, press);
  put(frame, mouthRollLower, 0.7f * tuck + 0.15f * press);
  put(frame, mouthRollUpper, 0.15f * press);
  float upper_up = 0.3f * tuck + 0.35f * part * open_lips;
  float lower_down = 0.45f * part * open_lips * (1.0f - tuck);
  put(frame, mouthUpperUpLeft, upper_up);
  put(frame, mouthUpperUpRight, upper_up);
  put(frame, mouthLowerDownLeft, lower_down);
  put(frame, mouthLowerDownRight, lower_down);
  put(frame, tongueOut, a[kTongue] * std::min(1.0f, lip_strength));
}

float Loudness::db_at(Seconds t) const {
  if (db.empty()) return reference_db;
  double position = (t - start_time) * fps;
  if (position <= 0.0) return db.front();
  auto last = static_cast<double>(db.size() - 1);
  if (position >= last) return db.back();
  auto lower = static_cast<std::size_t>(position);
  auto fraction = static_cast<float>(position - static_cast<double>(lower));
  return db[lower] + (db[lower + 1] - db[lower]) * fraction;
}

float Loudness::normalized_at(Seconds t, double range_db) const {
  if (!has_speech) return 0.0f;
  auto floor = reference_db - static_cast<float>(range_db);
  return clamp01((db_at(t) - floor) / static_cast<float>(range_db));
}

Loudness loudness_of(const audio::Features& features, double floor_db, double hold_seconds) {
  Loudness out;
  out.fps = features.fps;
  out.start_time = features.start_time;
  auto n = features.rms.size();
  std::vector<float> frame_db(n);
  for (std::size_t i = 0; i < n; ++i)
    frame_db[i] = 20.0f * std::log10(std::max(features.rms[i], kSilentRms));
  auto hold = static_cast<std::size_t>(std::lround(std::max(0.0, hold_seconds) * features.fps));
  std::vector<float> raw = frame_db;
  if (hold > 0)
    for (std::size_t i = 0; i < n; ++i) {
      auto lo = i >= hold ? i - hold : 0, hi = std::min(n - 1, i + hold);
      raw[i] = *std::max_element(frame_db.begin() + static_cast<long>(lo),
                                 frame_db.begin() + static_cast<long>(hi) + 1);
    }
  // A [1 2 1] / 4 kernel takes the frame-to-frame flicker of pitch pulses out of the envelope
  // without delaying it.
  out.db.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    float left = raw[i == 0 ? 0 : i - 1], right = raw[i + 1 < n ? i + 1 : i];
    out.db[i] = 0.25f * left + 0.5f * raw[i] + 0.25f * right;
  }
  std::vector<float> speech;
  for (float d : out.db)
    if (d > floor_db) speech.push_back(d);
  if (speech.empty()) return out;
  auto rank = static_cast<std::size_t>(kReferencePercentile * static_cast<double>(speech.size() - 1));
  std::nth_element(speech.begin(), speech.begin() + static_cast<long>(rank), speech.end());
  out.reference_db = speech[rank];
  out.has_speech = true;
  return out;
}

float jaw_gain(const JawLoudness& jaw, float normalized_loudness) {
  return static_cast<float>(jaw.gain_min + (jaw.gain_max - jaw.gain_min) * normalized_loudness);
}

void check_jaw_loudness(const JawLoudness& jaw, const char* who) {
  if (!(jaw.gain_min >= 0.0 && jaw.gain_min <= 2.0))
    fail("{}: jaw gain_min {} is outside [0, 2]", who, jaw.gain_min);
  if (!(jaw.gain_max >= jaw.gain_min && jaw.gain_max <= 2.0))
    fail("{}: jaw gain_max {} is outside [gain_min {}, 2]", who, jaw.gain_max, jaw.gain_min);
  if (!(jaw.range_db >= 6.0 && jaw.range_db <= 80.0))
    fail("{}: jaw range_db {} is outside [6, 80]", who, jaw.range_db);
}

int frame_count_for(Seconds duration, double fps) {
  if (!(duration > 0.0)) return 0;
  return static_cast<int>(std::floor(duration * fps + 1e-9)) + 1;
}

}  // namespace orate::face::detail
