// The audio-only lip model: no phonemes, only the per-frame features.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "articulators.hpp"
#include "orate/core/error.hpp"
#include "orate/face/coarticulation.hpp"

namespace orate::face {

namespace {

using namespace detail;

// Band edges (Hz): below kLowBandHz is where the first formant and voicing live, up to
// kMidBandHz the second formant (low for rounded vowels, high for spread ones), above
// kHighBandHz the frication noise of s, sh, f, th.
constexpr double kLowBandHz = 1000.0, kMidBandHz = 3000.0, kHighBandHz = 4000.0;
// Normalised loudness over which speech fades in from silence.
constexpr float kActivityRamp = 0.15f;
// Share of the energy above kHighBandHz from which a frame counts as fricative, and the span
// over which that cue ramps up.
constexpr float kFricativeRatio = 0.35f, kFricativeRamp = 0.3f;
// Spectral-centroid z-score to lip shape: rounding below the speaker's mean, spreading above.
constexpr float kRoundPerZ = 0.35f, kMaxRound = 0.7f;
constexpr float kSpreadPerZ = 0.25f, kMaxSpread = 0.4f;
// Stop consonants: a dip this many dB under the loudest frame within kDipWindowSeconds, fully
// closing (as far as kDipClosure) over the next kDipRampDb.
constexpr double kDipWindowSeconds = 0.12;
constexpr float kDipStartDb = 10.0f, kDipRampDb = 10.0f, kDipClosure = 0.6f;
// Voicing above which a frame's spectrum says something about the vowel.
constexpr float kVoicedThreshold = 0.5f;

double hz_to_mel(double hz) { return 2595.0 * std::log10(1.0 + hz / 700.0); }
double mel_to_hz(double mel) { return 700.0 * (std::pow(10.0, mel / 2595.0) - 1.0); }

void check_options(const AudioLipOptions& o) {
  constexpr const char* who = "audio lips";
  if (o.fps != 0.0 && !(o.fps > 0.0 && o.fps <= 1000.0))
    fail("{}: fps {} is outside (0, 1000]", who, o.fps);
  check_jaw_loudness(o.jaw, who);
  if (!(o.jaw_scale >= 0.0 && o.jaw_scale <= 1.0))
    fail("{}: jaw_scale {} is outside [0, 1]", who, o.jaw_scale);
  if (!(o.lip_strength >= 0.0 && o.lip_strength <= 2.0))
    fail("{}: lip_strength {} is outside [0, 2]", who, o.lip_strength);
  if (!(o.lead_seconds >= 0.0 && o.lead_seconds <= 0.2))
    fail("{}: lead_seconds {} is outside [0, 0.2]", who, o.lead_seconds);
  if (!(o.silence_db >= -90.0 && o.silence_db <= -20.0))
    fail("{}: silence_db {} is outside [-90, -20]", who, o.silence_db);
  if (!(o.smoothing_seconds >= 0.0 && o.smoothing_seconds <= 0.1))
    fail("{}: smoothing_seconds {} is outside [0, 0.1]", who, o.smoothing_seconds);
  if (!(o.mel_fmin >= 0.0 && o.mel_fmax > o.mel_fmin))
    fail("{}: mel range [{}, {}] is empty", who, o.mel_fmin, o.mel_fmax);
}

// Symmetric Gaussian smoothing of one parameter curve (sigma in frames), edges held.
std::vector<float> smooth(const std::vector<float>& x, double sigma_frames) {
  if (sigma_frames < 0.25 || x.size() < 2) return x;
  auto radius = static_cast<int>(std::ceil(3.0 * sigma_frames));
  std::vector<float> kernel(static_cast<std::size_t>(2 * radius + 1));
  for (int k = -radius; k <= radius; ++k)
    kernel[static_cast<std::size_t>(k + radius)] =
        static_cast<float>(std::exp(-0.5 * k * k / (sigma_frames * sigma_frames)));
  float norm = std::accumulate(kernel.begin(), kernel.end(), 0.0f);
  auto n = static_cast<int>(x.size());
  std::vector<float> out(x.size());
  for (int i = 0; i < n; ++i) {
    float sum = 0.0f;
    for (int k = -radius; k <= radius; ++k) {
      int j = std::clamp(i + k, 0, n - 1);
      sum += kernel[static_cast<std::size_t>(k + radius)] * x[static_cast<std::size_t>(j)];
    }
    out[static_cast<std::size_t>(i)] = sum / norm;
  }
  return out;
}

float interpolate(const std::vector<float>& curve, double position) {
  if (position <= 0.0) return curve.front();
  auto last = static_cast<double>(curve.size() - 1);
  if (position >= last) return curve.back();
  auto lower = static_cast<std::size_t>(position);
  auto fraction = static_cast<float>(position - static_cast<double>(lower));
  return curve[lower] + (curve[lower + 1] - curve[lower]) * fraction;
}

}  // namespace

FaceTrack coarticulate_audio(const audio::Features& features, const AudioLipOptions& options) {
  check_options(options);
  double fps = options.fps > 0.0 ? options.fps : (features.frame_count > 0 ? features.fps : 30.0);
  if (features.frame_count == 0) return FaceTrack::neutral(fps, 0, false, features.start_time);
  const auto frames = static_cast<std::size_t>(features.frame_count);
  if (features.n_mels < 8 || features.log_mel.size() != frames * static_cast<std::size_t>(features.n_mels))
    fail("audio lips: the features need log-mel bands (n_mels {} for {} frames)", features.n_mels,
         features.frame_count);
  if (features.rms.size() != frames || features.voicing.size() != frames)
    fail("audio lips: the features have {} RMS and {} voicing values for {} frames",
         features.rms.size(), features.voicing.size(), features.frame_count);

  // Band of each mel filter, from its centre frequency.
  const double mel_lo = hz_to_mel(options.mel_fmin), mel_hi = hz_to_mel(options.mel_fmax);
  std::vector<double> centre(static_cast<std::size_t>(features.n_mels));
  for (int b = 0; b < features.n_mels; ++b)
    centre[static_cast<std::size_t>(b)] =
        mel_to_hz(mel_lo + (mel_hi - mel_lo) * (b + 1) / (features.n_mels + 1.0));

  auto loudness = loudness_of(features);
  std::vector<float> activity(frames), level(frames), high_ratio(frames), centroid(frames);
  for (std::size_t i = 0; i < frames; ++i) {
    Seconds t = features.frame_time(static_cast<int>(i));
    level[i] = loudness.normalized_at(t, options.jaw.range_db);
    bool audible = loudness.db[i] > options.silence_db;
    activity[i] = audible ? smoothstep(level[i] / kActivityRamp) : 0.0f;
    double low = 0.0, mid = 0.0, high = 0.0, moment = 0.0;
    auto mel = features.log_mel_frame(static_cast<int>(i));
    for (std::size_t b = 0; b < mel.size(); ++b) {
      double power = std::exp(static_cast<double>(mel[b]));
      if (centre[b] < kLowBandHz) low += power;
      else if (centre[b] < kMidBandHz) mid += power;
      else if (centre[b] >= kHighBandHz) high += power;
      if (centre[b] < kMidBandHz) moment += power * centre[b];
    }
    double all = low + mid + high;
    high_ratio[i] = all > 0.0 ? static_cast<float>(high / all) : 0.0f;
    centroid[i] = low + mid > 0.0 ? static_cast<float>(moment / (low + mid)) : 0.0f;
  }

  // The speaker's mean and spread of the voiced centroid, so the lip shape is relative to them.
  double sum = 0.0, sum_sq = 0.0;
  int voiced = 0;
  for (std::size_t i = 0; i < frames; ++i) {
    if (features.voicing[i] < kVoicedThreshold || activity[i] < 0.5f) continue;
    sum += centroid[i];
    sum_sq += static_cast<double>(centroid[i]) * centroid[i];
    ++voiced;
  }
  double mean = voiced > 0 ? sum / voiced : 0.0;
  double stddev = voiced > 1 ? std::sqrt(std::max(0.0, sum_sq / voiced - mean * mean)) : 0.0;

  auto dip_half = static_cast<int>(std::lround(kDipWindowSeconds * features.fps));
  std::vector<std::vector<float>> curves(kArticulatorCount, std::vector<float>(frames));
  for (std::size_t i = 0; i < frames; ++i) {
    float act = activity[i];
    float voicing = std::clamp(features.voicing[i], 0.0f, 1.0f);
    float fricative = smoothstep((high_ratio[i] - kFricativeRatio) / kFricativeRamp) *
                      (1.0f - voicing) * act;
    float z = stddev > 0.0 ? static_cast<float>((centroid[i] - mean) / stddev) : 0.0f;
    float vowel = voicing >= kVoicedThreshold ? act : 0.0f;
    float round = std::clamp(-z * kRoundPerZ, 0.0f, kMaxRound) * vowel;
    float spread = std::clamp(z * kSpreadPerZ, 0.0f, kMaxSpread) * vowel;
    // A short dip under loud neighbours is a stop's closure.
    float loudest = loudness.db[i];
    auto lo = static_cast<std::size_t>(std::max<long>(0, static_cast<long>(i) - dip_half));
    auto hi = std::min(frames - 1, i + static_cast<std::size_t>(dip_half));
    for (auto j = lo; j <= hi; ++j) loudest = std::max(loudest, loudness.db[j]);
    float dip = loudness.has_speech && loudest > options.silence_db
                    ? smoothstep((loudest - loudness.db[i] - kDipStartDb) / kDipRampDb)
                    : 0.0f;
    float n = level[i];
    auto jaw = static_cast<float>(options.jaw_scale) * jaw_gain(options.jaw, n) * n * act *
               (1.0f - 0.6f * fricative);
    curves[kJaw][i] = jaw;
    curves[kClosure][i] = std::max(1.0f - act, kDipClosure * dip);
    curves[kFunnel][i] = 0.6f * round;
    curves[kPucker][i] = round;
    curves[kSpread][i] = std::max(spread, 0.4f * fricative);
    curves[kPart][i] = 0.3f * act * n + 0.4f * fricative;
  }
  double sigma = options.smoothing_seconds * features.fps;
  for (auto& curve : curves) curve = smooth(curve, sigma);

  Seconds duration = (features.frame_count - 1) / features.fps;
  int count = static_cast<int>(std::floor(duration * fps + 1e-9)) + 1;
  auto track = FaceTrack::neutral(fps, count, false, features.start_time);
  const auto lip_strength = static_cast<float>(options.lip_strength);
  for (int f = 0; f < count; ++f) {
    // The mouth moves ahead of the sound it makes.
    double position = (track.frame_time(f) + options.lead_seconds - features.start_time) * features.fps;
    Articulation a{};
    for (int k = 0; k < kArticulatorCount; ++k)
      a[static_cast<std::size_t>(k)] = interpolate(curves[static_cast<std::size_t>(k)], position);
    write_arkit(a, 1.0f, lip_strength, track.frame(f));
  }
  return track;
}

}  // namespace orate::face
