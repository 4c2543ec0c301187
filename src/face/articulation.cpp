#include "orate/face/articulation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>

#include "articulators.hpp"
#include "orate/core/error.hpp"
#include "orate/speech/phonemes.hpp"

namespace orate::face {

namespace {

using enum BlendShape;
using detail::smoothstep;

// While rounded or with the lower lip at the teeth, the corners may still spread this much.
constexpr float kRoundedSpreadMax = 0.1f;
// Protrusion and press left while the lower lip is tucked under the teeth.
constexpr float kLabiodentalProtrusionMax = 0.1f;

// Minimum pucker and funnel per rounded phoneme (before rounding_strength): /w uw/ protrude and
// compress, /ow ao/ open into a funnel, the rest in between.
struct Rounding {
  std::string_view symbol;
  float pucker, funnel;
};
constexpr Rounding kRounding[] = {
    {"W", 0.50f, 0.20f},  {"UW", 0.45f, 0.20f}, {"UE", 0.40f, 0.15f}, {"UH", 0.30f, 0.20f},
    {"OW", 0.30f, 0.35f}, {"OE", 0.30f, 0.30f}, {"AO", 0.15f, 0.30f}, {"OY", 0.15f, 0.30f},
};
constexpr Rounding kDefaultRounding = {"", 0.30f, 0.25f};

constexpr std::array kLipSyncShapes = [] {
  std::array<BlendShape, 4 + 23 + 1> out{};  // jaw, mouth, tongue groups
  std::size_t n = 0;
  for (int i = index(jawForward); i <= index(mouthUpperUpRight); ++i)
    out[n++] = static_cast<BlendShape>(i);
  out[n++] = tongueOut;
  return out;
}();

class Corrector {
 public:
  Corrector(FaceTrack& face, const CorrectionOptions& options) : face_(face), options_(options) {}

  float get(int f, BlendShape s) const { return face_.at(f, s); }

  // Moves channel s of frame f a share w of the way to `target`.
  void blend(int f, BlendShape s, float target, float w) {
    float v = face_.at(f, s);
    face_.set(f, s, v + (target - v) * w);
  }

  // Calls apply(frame, weight) for every frame within ramp of [start, end]; weight 1 inside,
  // falling smoothly to 0 at ramp beyond it.
  template <typename Apply>
  void over(Seconds start, Seconds end, double ramp, Apply&& apply) {
    const double t0 = face_.start_time, fps = face_.fps;
    auto first = static_cast<int>(std::floor((start - ramp - t0) * fps));
    auto last = static_cast<int>(std::ceil((end + ramp - t0) * fps));
    first = std::max(first, 0);
    last = std::min(last, face_.frame_count - 1);
    for (int f = first; f <= last; ++f) {
      Seconds t = face_.frame_time(f);
      double distance = t < start ? start - t : (t > end ? t - end : 0.0);
      float w = distance <= 0.0 ? 1.0f
                : ramp > 0.0    ? 1.0f - smoothstep(static_cast<float>(distance / ramp))
                                : 0.0f;
      if (w > 0.0f) apply(f, w);
    }
  }

  // A phoneme's hold: its span, widened to the two frames around its midpoint so that a phoneme
  // shorter than a frame still gets whole frames (and the face sampled at the midpoint obeys).
  TimeSpan hold_with_midpoint(Seconds start, Seconds end) const {
    Seconds mid = 0.5 * (start + end);
    double position = (mid - face_.start_time) * face_.fps;
    auto below = std::floor(position);
    Seconds before = face_.start_time + below / face_.fps;
    Seconds after = face_.start_time + (below + 1.0) / face_.fps;
    return {std::min(start, before), std::max(end, after)};
  }

  void silence(Seconds start, Seconds end, bool speech_before, bool speech_after) {
    const double ramp = options_.silence_ramp_seconds;
    auto first = std::max(0, static_cast<int>(std::ceil((start - face_.start_time) * face_.fps)));
    auto last = std::min(face_.frame_count - 1,
                         static_cast<int>(std::floor((end - face_.start_time) * face_.fps)));
    for (int f = first; f <= last; ++f) {
      Seconds t = face_.frame_time(f);
      float w = 1.0f;
      if (ramp > 0.0) {
        if (speech_before) w *= smoothstep(static_cast<float>((t - start) / ramp));
        if (speech_after) w *= smoothstep(static_cast<float>((end - t) / ramp));
      }
      if (w <= 0.0f) continue;
      float breath = breathing(t);
      for (BlendShape s : kLipSyncShapes)
        blend(f, s, s == jawOpen || s == mouthClose ? breath : 0.0f, w);
    }
  }

  void rounding(const Timed<speech::Phoneme>& p) {
    const Rounding* r = &kDefaultRounding;
    for (const auto& entry : kRounding)
      if (entry.symbol == p.value.symbol) r = &entry;
    auto strength = static_cast<float>(options_.rounding_strength);
    float pucker = std::min(1.0f, r->pucker * strength), funnel = std::min(1.0f, r->funnel * strength);
    over(p.start, p.end, options_.ramp_seconds, [&](int f, float w) {
      blend(f, mouthPucker, std::max(get(f, mouthPucker), pucker), w);
      blend(f, mouthFunnel, std::max(get(f, mouthFunnel), funnel), w);
      for (BlendShape s : {mouthStretchLeft, mouthStretchRight, mouthSmileLeft, mouthSmileRight})
        blend(f, s, std::min(get(f, s), kRoundedSpreadMax), w);
    });
  }

  void labiodental(const Timed<speech::Phoneme>& p) {
    auto hold = hold_with_midpoint(p.start, p.end);
    auto jaw_max = static_cast<float>(options_.labiodental_jaw_max);
    auto roll = static_cast<float>(options_.labiodental_roll_lower);
    auto upper = static_cast<float>(options_.labiodental_upper_up);
    auto part_max = static_cast<float>(options_.lip_part_max);
    over(hold.start, hold.end, options_.ramp_seconds, [&](int f, float w) {
      blend(f, jawOpen, std::min(get(f, jawOpen), jaw_max), w);
      blend(f, mouthClose, 0.0f, w);
      blend(f, mouthRollLower, std::max(get(f, mouthRollLower), roll), w);
      for (BlendShape s : {mouthUpperUpLeft, mouthUpperUpRight})
        blend(f, s, std::max(get(f, s), upper), w);
      for (BlendShape s : {mouthLowerDownLeft, mouthLowerDownRight})
        blend(f, s, std::min(get(f, s), part_max), w);
      for (BlendShape s : {mouthFunnel, mouthPucker, mouthPressLeft, mouthPressRight})
        blend(f, s, std::min(get(f, s), kLabiodentalProtrusionMax), w);
      blend(f, tongueOut, 0.0f, w);
    });
  }

  void bilabial(const Timed<speech::Phoneme>& p) {
    auto hold = hold_with_midpoint(p.start, p.end);
    auto jaw_min = static_cast<float>(options_.bilabial_jaw_min);
    auto jaw_max = static_cast<float>(options_.bilabial_jaw_max);
    // Nasal /m/ closes without the pressure build-up of the stops.
    auto press = static_cast<float>(options_.bilabial_press) * (p.value.symbol == "M" ? 0.5f : 1.0f);
    auto part_max = static_cast<float>(options_.lip_part_max);
    over(hold.start, hold.end, options_.ramp_seconds, [&](int f, float w) {
      float jaw = std::clamp(get(f, jawOpen), jaw_min, jaw_max);
      blend(f, jawOpen, jaw, w);
      blend(f, mouthClose, jaw, w);
      for (BlendShape s : {mouthPressLeft, mouthPressRight})
        blend(f, s, std::max(get(f, s), press), w);
      for (BlendShape s : {mouthLowerDownLeft, mouthLowerDownRight, mouthUpperUpLeft,
                           mouthUpperUpRight, mouthFunnel})
        blend(f, s, std::min(get(f, s), part_max), w);
      blend(f, tongueOut, 0.0f, w);
    });
  }

  void clamp_all() {
    for (auto& w : face_.weights) w = std::clamp(w, 0.0f, 1.0f);
    for (int f = 0; f < face_.frame_count; ++f)
      face_.set(f, mouthClose, std::min(get(f, mouthClose), get(f, jawOpen)));
  }

 private:
  float breathing(Seconds t) const {
    double phase = 2.0 * std::numbers::pi * t / options_.breathing_period;
    return static_cast<float>(options_.breathing_amplitude * 0.5 * (1.0 - std::cos(phase)));
  }

  FaceTrack& face_;
  const CorrectionOptions& options_;
};

void check_options(const CorrectionOptions& o) {
  constexpr const char* who = "articulation correction";
  check_option(who, "ramp_seconds", o.ramp_seconds, 0.0, 0.3);
  check_option(who, "bilabial_jaw_min", o.bilabial_jaw_min, 0.0, 0.3);
  check_option(who, "bilabial_jaw_max", o.bilabial_jaw_max, o.bilabial_jaw_min, 0.5);
  check_option(who, "bilabial_press", o.bilabial_press, 0.0, 1.0);
  check_option(who, "lip_part_max", o.lip_part_max, 0.0, 0.2);
  check_option(who, "labiodental_roll_lower", o.labiodental_roll_lower, 0.0, 1.0);
  check_option(who, "labiodental_upper_up", o.labiodental_upper_up, 0.0, 1.0);
  check_option(who, "labiodental_jaw_max", o.labiodental_jaw_max, 0.0, 0.5);
  check_option(who, "rounding_strength", o.rounding_strength, 0.0, 2.0);
  check_option(who, "silence_ramp_seconds", o.silence_ramp_seconds, 0.0, 1.0);
  check_option(who, "breathing_amplitude", o.breathing_amplitude, 0.0, 0.1);
  check_option(who, "breathing_period", o.breathing_period, 1.0, 20.0);
}

}  // namespace

FaceTrack correct_articulation(const FaceTrack& face, const speech::SpeechTrack& speech,
                               const CorrectionOptions& options) {
  check_options(options);
  if (!(face.fps > 0.0 && face.fps <= 1000.0))
    fail("articulation correction: fps {} is outside (0, 1000]", face.fps);
  if (face.frame_count < 0 ||
      face.weights.size() != static_cast<std::size_t>(face.frame_count) * kBlendShapeCount)
    fail("articulation correction: {} weights for {} frames of {} channels", face.weights.size(),
         face.frame_count, kBlendShapeCount);
  for (std::size_t k = 0; k < face.weights.size(); ++k)
    if (!std::isfinite(face.weights[k]))
      fail("articulation correction: frame {}, {}: weight is not finite", k / kBlendShapeCount,
           name(blend_shape_at(static_cast<int>(k % kBlendShapeCount))));
  if (!speech.phonemes.empty()) speech::check_track(speech);

  FaceTrack out = face;
  Corrector corrector(out, options);
  const auto& phonemes = speech.phonemes;

  if (options.silence) {
    for (std::size_t i = 0; i < phonemes.size();) {
      if (phonemes[i].value.symbol != speech::kSilence) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j + 1 < phonemes.size() && phonemes[j + 1].value.symbol == speech::kSilence) ++j;
      corrector.silence(phonemes[i].start, phonemes[j].end, i > 0, j + 1 < phonemes.size());
      i = j + 1;
    }
  }
  using speech::Viseme;
  if (options.rounding)
    for (const auto& p : phonemes)
      if (speech::viseme_of(p.value.symbol) == Viseme::rounded_vowel) corrector.rounding(p);
  if (options.labiodental)
    for (const auto& p : phonemes)
      if (speech::viseme_of(p.value.symbol) == Viseme::labiodental) corrector.labiodental(p);
  if (options.bilabial)
    for (const auto& p : phonemes)
      if (speech::viseme_of(p.value.symbol) == Viseme::bilabial) corrector.bilabial(p);
  corrector.clamp_all();
  return out;
}

}  // namespace orate::face
