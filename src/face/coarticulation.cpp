#include "orate/face/coarticulation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>

#include "articulators.hpp"
#include "orate/core/error.hpp"
#include "orate/speech/phonemes.hpp"

namespace orate::face {

namespace {

using namespace detail;
using speech::Viseme;

// Dominance groups (Cohen & Massaro 1993 give each phoneme a dominance per articulatory
// parameter; here parameters that move together share one). The jaw group is also JALI's JA
// axis, the lip and shape groups its LI axis.
enum Group : int { kJawGroup, kLipGroup, kShapeGroup };
inline constexpr int kGroupCount = 3;

constexpr std::array<Group, kArticulatorCount> kGroupOf = {
    kJawGroup,    // jaw
    kLipGroup,    // closure
    kLipGroup,    // press
    kLipGroup,    // funnel: an open tube needs open lips, so it follows the closure's dominance
    kShapeGroup,  // pucker
    kShapeGroup,  // spread
    kLipGroup,    // tuck
    kLipGroup,    // part
    kJawGroup,    // tongue
};

// Dominance D(d) = alpha * exp(-(theta * d)^c) at distance d (s) before a gesture's plateau
// (theta = anticipation rate) or after it (carry-over rate), at the reference speech rate
// (Cohen & Massaro 1993). Lip rounding and spreading anticipate longest, with c = 1's long tail:
// they spread back over several consonants that do not specify them (Benguerel & Cowan 1974: up
// to 4-6 consonants before a rounded vowel; Bell-Berti & Harris 1982). Lip closure and opening
// are fast and local, c = 2: a bilabial dominates its own frames strongly without dragging the
// lips of a vowel 100 ms away.
struct Rates {
  float anticipation;
  float carryover;
  float exponent;  // c
};
constexpr std::array<Rates, kGroupCount> kRates = {{
    {16.0f, 20.0f, 1.0f},  // jaw: about 60 ms / 50 ms time constants
    {30.0f, 40.0f, 2.0f},  // lips (closure, press, funnel, tuck, parting): 33 ms / 25 ms
    {8.0f, 12.0f, 1.0f},   // lip shape: rounding and spreading
}};

// The middle share of a segment over which its dominance is flat (the gesture is "on target").
constexpr float kPlateauShare = 0.5f;
// Lip dominance of a bilabial: high, since the lips must meet whatever the neighbours.
constexpr float kBilabialLips = 8.0f;
// Lip dominance of unrounded vowels: they need open lips, but yield to a closure.
constexpr float kVowelLips = 1.5f;
// A typical phoneme at 175 words per minute (espeak's default rate): 12-13 phonemes per second.
constexpr double kReferencePhonemeSeconds = 0.08;
// Limits of the speech-rate factor: phonemes twice as long or short as the reference at most.
constexpr double kMinRateFactor = 0.5, kMaxRateFactor = 2.0;
// Neighbours (each side) over which the local phoneme duration is averaged.
constexpr int kRateNeighbours = 3;
// Last share of the reach over which dominance tapers to zero (no step when a gesture enters).
constexpr float kTaperShare = 0.3f;
// The jaw's loudness is the syllable's: the loudest frame within this distance (about half a
// syllable at 175 words per minute), over frames louder than the floor (dBFS).
constexpr double kSyllableHoldSeconds = 0.08;
constexpr double kLoudnessFloorDb = -60.0;
// Share of a diphthong's segment given to its first target.
constexpr float kDiphthongSplit = 0.55f;

struct Gesture {
  Articulation target;
  std::array<float, kGroupCount> dominance;  // Cohen-Massaro magnitude alpha per group
  // Middle share of the segment held on target. Lip closures (stops, nasals, fricatives made
  // with the lips) hold for their whole acoustic segment: it is the time the lips are shut.
  float plateau = kPlateauShare;
};

// Targets per viseme class: jaw, closure, press, funnel, pucker, spread, tuck, part, tongue;
// dominance: jaw, lips, shape. Bilabials dominate the lips strongly (the lips must meet whatever
// the neighbours); consonants that leave the lips free (alveolar, velar, glottal) have weak lip
// dominance so their neighbours' shapes show through them.
Gesture class_gesture(Viseme viseme) {
  switch (viseme) {
    using enum Viseme;
    case silence: return {kRest, {1.0f, 0.6f, 0.3f}};
    case bilabial: return {{0.12f, 1.0f, 0.35f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f}, {2.0f, kBilabialLips, 0.3f}, 1.0f};
    case labiodental: return {{0.10f, 0.0f, 0.0f, 0.0f, 0.0f, 0.1f, 1.0f, 0.2f, 0.0f}, {1.5f, 4.0f, 0.5f}, 1.0f};
    case dental: return {{0.15f, 0.0f, 0.0f, 0.0f, 0.0f, 0.15f, 0.0f, 0.35f, 0.3f}, {0.8f, 1.5f, 0.3f}};
    case alveolar: return {{0.12f, 0.0f, 0.0f, 0.0f, 0.0f, 0.1f, 0.0f, 0.2f, 0.0f}, {0.6f, 0.6f, 0.2f}};
    case sibilant: return {{0.05f, 0.0f, 0.0f, 0.0f, 0.0f, 0.45f, 0.0f, 0.45f, 0.0f}, {1.5f, 1.0f, 0.6f}};
    case postalveolar: return {{0.08f, 0.0f, 0.0f, 0.55f, 0.2f, 0.0f, 0.0f, 0.35f, 0.0f}, {1.2f, 1.0f, 1.2f}};
    case velar: return {{0.25f, 0.0f, 0.0f, 0.0f, 0.0f, 0.05f, 0.0f, 0.15f, 0.0f}, {0.4f, 0.4f, 0.15f}};
    case glottal: return {{0.3f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.1f, 0.0f}, {0.1f, 0.1f, 0.1f}};
    case rhotic: return {{0.15f, 0.0f, 0.0f, 0.3f, 0.3f, 0.0f, 0.0f, 0.15f, 0.0f}, {0.7f, 0.7f, 1.0f}};
    case palatal: return {{0.10f, 0.0f, 0.0f, 0.0f, 0.0f, 0.5f, 0.0f, 0.2f, 0.0f}, {0.7f, 0.6f, 0.8f}};
    case rounded_vowel: return {{0.30f, 0.0f, 0.0f, 0.45f, 0.55f, 0.0f, 0.0f, 0.1f, 0.0f}, {1.0f, 0.8f, 1.5f}};
    case open_vowel: return {{0.65f, 0.0f, 0.0f, 0.0f, 0.0f, 0.1f, 0.0f, 0.35f, 0.0f}, {1.0f, kVowelLips, 0.5f}};
    case mid_vowel: return {{0.45f, 0.0f, 0.0f, 0.0f, 0.0f, 0.2f, 0.0f, 0.3f, 0.0f}, {1.0f, kVowelLips, 0.5f}};
    case close_vowel: return {{0.20f, 0.0f, 0.0f, 0.0f, 0.0f, 0.45f, 0.0f, 0.2f, 0.0f}, {1.0f, kVowelLips, 0.8f}};
  }
  return {kRest, {0.6f, 0.6f, 0.3f}};
}

// Finer targets for single phonemes of a class (negative = keep the class's value).
struct Refinement {
  std::string_view symbol;
  float jaw, funnel, pucker, spread, press;
};
constexpr Refinement kRefinements[] = {
    {"AA", 0.70f, -1, -1, 0.05f, -1}, {"AE", 0.60f, -1, -1, 0.25f, -1},
    {"AH", 0.50f, -1, -1, -1, -1},    {"AO", 0.45f, 0.50f, 0.20f, -1, -1},
    {"UH", 0.20f, 0.35f, 0.45f, -1, -1}, {"UW", 0.12f, 0.25f, 0.75f, -1, -1},
    {"W", 0.08f, 0.25f, 0.80f, -1, -1},  {"UE", 0.12f, 0.15f, 0.65f, -1, -1},
    {"OE", 0.30f, 0.40f, 0.40f, -1, -1}, {"IY", 0.12f, -1, -1, 0.55f, -1},
    {"IH", 0.20f, -1, -1, 0.35f, -1},    {"ER", 0.20f, 0.35f, 0.25f, -1, -1},
    {"R", 0.12f, 0.30f, 0.35f, -1, -1},  {"L", 0.18f, -1, -1, -1, -1},
    {"P", -1, -1, -1, -1, 0.50f},        {"B", -1, -1, -1, -1, 0.40f},
    {"M", -1, -1, -1, -1, 0.25f},
};

// Diphthongs glide between two targets.
struct Diphthong {
  std::string_view symbol, first, second;
};
constexpr Diphthong kDiphthongs[] = {
    {"AW", "AA", "UH"}, {"AY", "AA", "IY"}, {"EY", "EH", "IY"},
    {"OY", "AO", "IY"}, {"OW", "AO", "UH"},
};

Gesture gesture_of(std::string_view symbol) {
  const auto* info = speech::find_phoneme(symbol);
  // A symbol outside the inventory is a sound we do not know: let its neighbours shape it.
  Gesture g = class_gesture(info ? info->viseme : Viseme::glottal);
  for (const auto& r : kRefinements) {
    if (r.symbol != symbol) continue;
    if (r.jaw >= 0) g.target[kJaw] = r.jaw;
    if (r.funnel >= 0) g.target[kFunnel] = r.funnel;
    if (r.pucker >= 0) g.target[kPucker] = r.pucker;
    if (r.spread >= 0) g.target[kSpread] = r.spread;
    if (r.press >= 0) g.target[kPress] = r.press;
  }
  if (symbol == "W") g.dominance[kShapeGroup] = 2.0f;  // a glide whose whole point is rounding
  return g;
}

// Stressed vowels open wider, unstressed ones less (reduction).
float stress_factor(int stress) {
  switch (stress) {
    case 1: return 1.1f;
    case 0: return 0.85f;
    default: return 1.0f;
  }
}

struct Segment {
  double start = 0.0, end = 0.0;  // gesture span (acoustic span moved earlier by the lead)
  Gesture gesture;
  float rate = 1.0f;  // time-constant scale from the local speech rate
};

std::vector<Segment> build_segments(const speech::SpeechTrack& speech,
                                    const CoarticulationOptions& options) {
  const auto& phonemes = speech.phonemes;
  // Local speech rate: mean duration of the neighbouring non-silent phonemes.
  std::vector<std::size_t> voiced;
  for (std::size_t i = 0; i < phonemes.size(); ++i)
    if (phonemes[i].value.symbol != speech::kSilence) voiced.push_back(i);
  std::vector<float> rate(phonemes.size(), 1.0f);
  for (std::size_t k = 0; k < voiced.size(); ++k) {
    auto lo = k >= kRateNeighbours ? k - kRateNeighbours : 0;
    auto hi = std::min(voiced.size() - 1, k + kRateNeighbours);
    double total = 0.0;
    for (auto j = lo; j <= hi; ++j) total += phonemes[voiced[j]].duration();
    double local = total / static_cast<double>(hi - lo + 1);
    double factor = std::clamp(kReferencePhonemeSeconds / std::max(local, 1e-3), kMinRateFactor,
                               kMaxRateFactor);
    rate[voiced[k]] = static_cast<float>(std::pow(factor, options.rate_adaptation));
  }

  std::vector<Segment> segments;
  segments.reserve(phonemes.size() + 8);
  for (std::size_t i = 0; i < phonemes.size(); ++i) {
    const auto& p = phonemes[i];
    const bool silent = p.value.symbol == speech::kSilence;
    // A gesture starts moving ahead of its sound but ends with it (a stop's release is its
    // burst). Silence is not a gesture of the mouth: it does not lead.
    double lead = silent ? 0.0 : options.lead_seconds;
    double start = p.start - lead, end = p.end;
    float stress = stress_factor(p.value.stress);
    const Diphthong* diphthong = nullptr;
    for (const auto& d : kDiphthongs)
      if (d.symbol == p.value.symbol) diphthong = &d;
    if (diphthong) {
      double split = start + (end - start) * kDiphthongSplit;
      auto first = gesture_of(diphthong->first), second = gesture_of(diphthong->second);
      first.target[kJaw] *= stress;
      segments.push_back({start, split, first, rate[i]});
      segments.push_back({split, end, second, rate[i]});
    } else {
      auto g = gesture_of(p.value.symbol);
      const auto* info = speech::find_phoneme(p.value.symbol);
      if (info && info->phoneme_class == speech::PhonemeClass::vowel) g.target[kJaw] *= stress;
      segments.push_back({start, end, g, rate[i]});
    }
  }
  return segments;
}

void check_options(const CoarticulationOptions& o) {
  constexpr const char* who = "coarticulation";
  if (o.fps != 0.0 && !(o.fps > 0.0 && o.fps <= 1000.0))
    fail("{}: fps {} is outside (0, 1000]", who, o.fps);
  check_jaw_loudness(o.jaw, who);
  if (!(o.lip_strength >= 0.0 && o.lip_strength <= 2.0))
    fail("{}: lip_strength {} is outside [0, 2]", who, o.lip_strength);
  if (!(o.coarticulation >= 0.25 && o.coarticulation <= 4.0))
    fail("{}: coarticulation {} is outside [0.25, 4]", who, o.coarticulation);
  if (!(o.rate_adaptation >= 0.0 && o.rate_adaptation <= 1.0))
    fail("{}: rate_adaptation {} is outside [0, 1]", who, o.rate_adaptation);
  if (!(o.lead_seconds >= 0.0 && o.lead_seconds <= 0.1))
    fail("{}: lead_seconds {} is outside [0, 0.1]", who, o.lead_seconds);
  if (!(o.max_reach_seconds >= 0.1 && o.max_reach_seconds <= 0.5))
    fail("{}: max_reach_seconds {} is outside [0.1, 0.5]", who, o.max_reach_seconds);
}

}  // namespace

FaceTrack coarticulate(const speech::SpeechTrack& speech, const audio::Features& features,
                       const CoarticulationOptions& options) {
  check_options(options);
  if (speech.phonemes.empty()) {
    AudioLipOptions audio_options;
    audio_options.fps = options.fps;
    audio_options.jaw = options.jaw;
    audio_options.lip_strength = options.lip_strength;
    return coarticulate_audio(features, audio_options);
  }
  speech::check_track(speech);

  double fps = options.fps > 0.0 ? options.fps : (features.frame_count > 0 ? features.fps : 30.0);
  Seconds duration = std::max(speech.phonemes.back().end, speech.audio.duration());
  auto track = FaceTrack::neutral(fps, frame_count_for(duration, fps));
  auto segments = build_segments(speech, options);
  auto loudness = loudness_of(features, kLoudnessFloorDb, kSyllableHoldSeconds);
  const bool use_loudness = features.frame_count > 0 && loudness.has_speech;
  const auto reach = static_cast<float>(options.max_reach_seconds);
  const auto taper_start = reach * (1.0f - kTaperShare);
  const auto spread = static_cast<float>(options.coarticulation);
  const auto lip_strength = static_cast<float>(options.lip_strength);

  std::size_t first = 0;  // first segment that can still reach the current frame
  for (int f = 0; f < track.frame_count; ++f) {
    double t = track.frame_time(f);
    while (first < segments.size() && segments[first].end + reach < t) ++first;
    std::array<float, kArticulatorCount> weighted{};
    std::array<float, kGroupCount> total{};
    for (std::size_t s = first; s < segments.size(); ++s) {
      const auto& seg = segments[s];
      if (seg.start - reach > t) break;
      double inset = 0.5 * (1.0 - seg.gesture.plateau) * (seg.end - seg.start);
      double plateau_start = seg.start + inset, plateau_end = seg.end - inset;
      float distance = 0.0f;
      bool ahead = false;  // the gesture is still to come: anticipation
      if (t < plateau_start) {
        distance = static_cast<float>(plateau_start - t);
        ahead = true;
      } else if (t > plateau_end) {
        distance = static_cast<float>(t - plateau_end);
      }
      if (distance >= reach) continue;
      float taper = 1.0f - smoothstep((distance - taper_start) / (reach - taper_start));
      for (int g = 0; g < kGroupCount; ++g) {
        const auto& r = kRates[static_cast<std::size_t>(g)];
        float theta = (ahead ? r.anticipation : r.carryover) * seg.rate / spread;
        float x = theta * distance;
        float decay = r.exponent == 1.0f   ? std::exp(-x)
                      : r.exponent == 2.0f ? std::exp(-x * x)
                                           : std::exp(-std::pow(x, r.exponent));
        float d = seg.gesture.dominance[static_cast<std::size_t>(g)] * decay *
                  taper;
        total[static_cast<std::size_t>(g)] += d;
        for (int k = 0; k < kArticulatorCount; ++k)
          if (kGroupOf[static_cast<std::size_t>(k)] == g)
            weighted[static_cast<std::size_t>(k)] += d * seg.gesture.target[static_cast<std::size_t>(k)];
      }
    }
    Articulation a = kRest;
    for (int k = 0; k < kArticulatorCount; ++k) {
      float sum = total[static_cast<std::size_t>(kGroupOf[static_cast<std::size_t>(k)])];
      if (sum > 0.0f) a[static_cast<std::size_t>(k)] = weighted[static_cast<std::size_t>(k)] / sum;
    }
    float gain = use_loudness ? jaw_gain(options.jaw, loudness.normalized_at(t, options.jaw.range_db))
                              : 1.0f;
    write_arkit(a, gain, lip_strength, track.frame(f));
  }
  return track;
}

}  // namespace orate::face
