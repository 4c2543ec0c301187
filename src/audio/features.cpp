#include "orate/audio/features.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstring>
#include <limits>
#include <mutex>
#include <numbers>
#include <numeric>
#include <vector>

#include "orate/core/error.hpp"

namespace orate::audio {

namespace {

// Floor of the power spectrum before the log: -100 dB below the peak-bin power of a full-scale
// sine (the spectrum is scaled so that such a sine gives 0.25), below 16-bit quantisation noise.
constexpr float kPowerFloor = 1e-10f;
// The onset envelope compares spectra above a higher floor (about -74 dB re full scale), so that
// noise deep in a pause does not register as spectral change, as librosa's top_db does.
constexpr float kOnsetPowerFloor = 1e-8f;
// Frames quieter than this (RMS, dB re full scale) are silent: no pitch, no onset, no accent.
constexpr double kSilenceDbfs = -50.0;
constexpr float kStddevFloor = 1e-5f;

// The internal analysis hop is at most half the window (50% overlap), so that an event between two
// output frames still falls near a window's centre; output frames are every k-th internal frame.
constexpr double kMaxHopOverWindow = 0.5;

// Onset peak picking (seconds), after librosa.onset.onset_detect: a peak is the maximum within
// +-kOnsetMaxWindow, exceeds the mean within +-kOnsetMeanWindow by kOnsetDelta (natural-log
// power units, mean over bands) and is at least kOnsetMinGap after the previous onset.
constexpr double kOnsetMaxWindow = 0.03;
constexpr double kOnsetMeanWindow = 0.10;
constexpr double kOnsetMinGap = 0.05;
constexpr float kOnsetDelta = 0.35f;

// Syllable nuclei (after de Jong & Wempe 2009): peaks of the smoothed intensity in voiced frames,
// within kAccentRangeDb of the loudest voiced frame, separated from the previous nucleus by a dip
// of kAccentMinDipDb or an unvoiced stretch, and at least kAccentMinGap apart.
constexpr double kAccentSmoothWindow = 0.04;  // seconds, each side (Hann weights)
constexpr double kAccentRangeDb = 25.0;
constexpr double kAccentMinDipDb = 2.0;
constexpr double kAccentMinGap = 0.12;
// Pitch raised above the speaker's median adds this much to a nucleus' strength, per semitone.
constexpr double kAccentDbPerSemitone = 1.0;

// YIN's lag range starts here at the least: shorter lags cannot be resolved.
constexpr int kMinYinLag = 2;

// The FFTW planner is not thread-safe (execution with the new-array functions is).
std::mutex& fftw_planner_mutex() {
  static std::mutex mutex;
  return mutex;
}

template <typename T>
struct FftwBuffer {
  explicit FftwBuffer(std::size_t count)
      : data(static_cast<T*>(fftwf_malloc(sizeof(T) * count))), size(count) {
    if (!data) fail("extract_features: out of memory for a {}-point FFT buffer", count);
    std::memset(static_cast<void*>(data), 0, sizeof(T) * count);
  }
  ~FftwBuffer() { fftwf_free(data); }
  FftwBuffer(const FftwBuffer&) = delete;
  FftwBuffer& operator=(const FftwBuffer&) = delete;
  T* data;
  std::size_t size;
};

class FftwPlan {
 public:
  explicit FftwPlan(fftwf_plan plan) : plan_(plan) {
    if (!plan_) fail("extract_features: FFTW could not plan a transform");
  }
  ~FftwPlan() {
    std::lock_guard lock(fftw_planner_mutex());
    fftwf_destroy_plan(plan_);
  }
  FftwPlan(const FftwPlan&) = delete;
  FftwPlan& operator=(const FftwPlan&) = delete;
  fftwf_plan get() const { return plan_; }

 private:
  fftwf_plan plan_;
};

FftwPlan plan_forward(int size, float* in, fftwf_complex* out) {
  std::lock_guard lock(fftw_planner_mutex());
  return FftwPlan(fftwf_plan_dft_r2c_1d(size, in, out, FFTW_ESTIMATE));
}

FftwPlan plan_inverse(int size, fftwf_complex* in, float* out) {
  std::lock_guard lock(fftw_planner_mutex());
  return FftwPlan(fftwf_plan_dft_c2r_1d(size, in, out, FFTW_ESTIMATE));
}

int next_power_of_two(int n) {
  int p = 1;
  while (p < n) p *= 2;
  return p;
}

double amplitude_from_db(double db) {
  return std::pow(10.0, db / 20.0);
}

void validate(const FeatureOptions& o, int sample_rate) {
  constexpr const char* kWhat = "feature options";
  if (sample_rate <= 0) fail("{}: audio sample rate {} Hz must be positive", kWhat, sample_rate);
  const double nyquist = sample_rate / 2.0;
  // Written as negated ranges so that NaN is refused too.
  if (!(o.fps > 0.0 && o.fps <= 1000.0)) fail("{}: fps {} is outside (0, 1000]", kWhat, o.fps);
  if (!(o.n_mels >= 8 && o.n_mels <= 128))
    fail("{}: n_mels {} is outside [8, 128]", kWhat, o.n_mels);
  if (!(o.n_mfcc >= 1 && o.n_mfcc <= o.n_mels))
    fail("{}: n_mfcc {} is outside [1, n_mels = {}]", kWhat, o.n_mfcc, o.n_mels);
  if (!(o.window_seconds >= 0.005 && o.window_seconds <= 0.1))
    fail("{}: window_seconds {} is outside [0.005, 0.1]", kWhat, o.window_seconds);
  if (!(o.mel_fmin >= 0.0)) fail("{}: mel_fmin {} Hz must be at least 0", kWhat, o.mel_fmin);
  if (!(o.mel_fmax > o.mel_fmin && o.mel_fmax <= nyquist))
    fail(
        "{}: mel_fmax {} Hz must be above mel_fmin ({} Hz) and at most the Nyquist frequency "
        "({} Hz)",
        kWhat, o.mel_fmax, o.mel_fmin, nyquist);
  if (!(o.f0_min >= 20.0)) fail("{}: f0_min {} Hz must be at least 20 Hz", kWhat, o.f0_min);
  if (!(o.f0_max > o.f0_min && o.f0_max <= sample_rate / static_cast<double>(kMinYinLag)))
    fail("{}: f0_max {} Hz must be above f0_min ({} Hz) and at most {} Hz at {} Hz", kWhat,
         o.f0_max, o.f0_min, sample_rate / kMinYinLag, sample_rate);
  if (!(o.yin_threshold > 0.0 && o.yin_threshold < 1.0))
    fail("{}: yin_threshold {} is outside (0, 1)", kWhat, o.yin_threshold);
  if (!std::isfinite(o.start_time)) fail("{}: start_time {} is not finite", kWhat, o.start_time);
}

double hz_to_mel(double hz) {
  return 2595.0 * std::log10(1.0 + hz / 700.0);
}
double mel_to_hz(double mel) {
  return 700.0 * (std::pow(10.0, mel / 2595.0) - 1.0);
}

// Triangular HTK filters (peak 1) over FFT bins, stored sparsely.
struct MelFilterbank {
  std::vector<int> first_bin;
  std::vector<int> offset;  // into weights; band b's weights are [offset[b], offset[b + 1])
  std::vector<float> weights;

  MelFilterbank(int n_mels, int fft_size, int sample_rate, double fmin, double fmax) {
    const double mel_lo = hz_to_mel(fmin);
    const double mel_hi = hz_to_mel(fmax);
    std::vector<double> edges(static_cast<std::size_t>(n_mels) + 2);
    for (std::size_t i = 0; i < edges.size(); ++i)
      edges[i] = mel_to_hz(mel_lo + (mel_hi - mel_lo) * static_cast<double>(i) /
                                        static_cast<double>(n_mels + 1));
    const int bins = fft_size / 2 + 1;
    const double bin_hz = static_cast<double>(sample_rate) / fft_size;
    offset.push_back(0);
    for (int band = 0; band < n_mels; ++band) {
      const double lo = edges[band], centre = edges[band + 1], hi = edges[band + 2];
      int first = -1;
      for (int k = 0; k < bins; ++k) {
        const double f = k * bin_hz;
        double w = 0.0;
        if (f > lo && f <= centre)
          w = (f - lo) / (centre - lo);
        else if (f > centre && f < hi)
          w = (hi - f) / (hi - centre);
        if (w <= 0.0) {
          if (first >= 0) break;
          continue;
        }
        if (first < 0) first = k;
        weights.push_back(static_cast<float>(w));
      }
      first_bin.push_back(std::max(first, 0));
      offset.push_back(static_cast<int>(weights.size()));
    }
  }

  void apply(const float* power, float* mel) const {
    const auto bands = first_bin.size();
    for (std::size_t b = 0; b < bands; ++b) {
      const float* p = power + first_bin[b];
      float sum = 0.0f;
      for (int w = offset[b]; w < offset[b + 1]; ++w) sum += weights[w] * p[w - offset[b]];
      mel[b] = sum;
    }
  }
};

// Orthonormal DCT-II rows 0..n_mfcc-1 over n_mels inputs.
std::vector<float> dct_matrix(int n_mfcc, int n_mels) {
  std::vector<float> matrix(static_cast<std::size_t>(n_mfcc) * n_mels);
  for (int k = 0; k < n_mfcc; ++k) {
    const double scale = std::sqrt((k == 0 ? 1.0 : 2.0) / n_mels);
    for (int m = 0; m < n_mels; ++m)
      matrix[static_cast<std::size_t>(k) * n_mels + m] =
          static_cast<float>(scale * std::cos(std::numbers::pi * k * (m + 0.5) / n_mels));
  }
  return matrix;
}

// Sum of squares with independent partial sums: a single double accumulator serialises the loop
// on the add latency (it was a third of the run time).
double sum_of_squares(const float* values, int count) {
  constexpr int kLanes = 8;
  float partial[kLanes] = {};
  int i = 0;
  for (; i + kLanes <= count; i += kLanes)
    for (int lane = 0; lane < kLanes; ++lane) partial[lane] += values[i + lane] * values[i + lane];
  double total = 0.0;
  for (float p : partial) total += p;
  for (; i < count; ++i) total += static_cast<double>(values[i]) * values[i];
  return total;
}

// Copies samples [begin, begin + count) of `samples` into `out`, zeros outside the signal.
void copy_padded(const std::vector<float>& samples, long long begin, int count, float* out) {
  const auto n = static_cast<long long>(samples.size());
  const long long lo = std::clamp(begin, 0LL, n);
  const long long hi = std::clamp(begin + count, 0LL, n);
  std::fill(out, out + count, 0.0f);
  if (hi > lo) std::copy(samples.data() + lo, samples.data() + hi, out + (lo - begin));
}

struct PitchEstimate {
  float f0 = 0.0f;
  float voicing = 0.0f;
};

// YIN (de Cheveigne & Kawahara 2002) on one frame of 2 * max_lag samples. The difference function
// d(t) = e(0) + e(t) - 2 r(t) takes its cross term r from one FFT correlation, so a frame costs
// three FFTs instead of max_lag^2 multiply-adds.
class Yin {
 public:
  Yin(int sample_rate, const FeatureOptions& o)
      : sample_rate_(sample_rate),
        min_lag_(std::max(kMinYinLag, static_cast<int>(std::floor(sample_rate / o.f0_max)))),
        max_lag_(std::max(min_lag_ + 2, static_cast<int>(std::ceil(sample_rate / o.f0_min)))),
        window_(max_lag_),
        frame_(window_ + max_lag_ + 1),
        fft_size_(next_power_of_two(frame_)),
        threshold_(static_cast<float>(o.yin_threshold)),
        frame_buffer_(static_cast<std::size_t>(fft_size_)),
        head_buffer_(static_cast<std::size_t>(fft_size_)),
        frame_spectrum_(static_cast<std::size_t>(fft_size_ / 2 + 1)),
        head_spectrum_(static_cast<std::size_t>(fft_size_ / 2 + 1)),
        correlation_(static_cast<std::size_t>(fft_size_)),
        forward_(plan_forward(fft_size_, frame_buffer_.data, frame_spectrum_.data)),
        inverse_(plan_inverse(fft_size_, frame_spectrum_.data, correlation_.data)),
        energy_prefix_(static_cast<std::size_t>(frame_) + 1),
        cmnd_(static_cast<std::size_t>(max_lag_) + 2) {}

  int frame_length() const { return frame_; }

  PitchEstimate estimate(const std::vector<float>& samples, long long centre) {
    const long long begin = centre - frame_ / 2;
    copy_padded(samples, begin, frame_, frame_buffer_.data);
    std::fill(frame_buffer_.data + frame_, frame_buffer_.data + fft_size_, 0.0f);
    std::copy(frame_buffer_.data, frame_buffer_.data + window_, head_buffer_.data);
    std::fill(head_buffer_.data + window_, head_buffer_.data + fft_size_, 0.0f);

    energy_prefix_[0] = 0.0;
    for (int i = 0; i < frame_; ++i) {
      const double x = frame_buffer_.data[i];
      energy_prefix_[i + 1] = energy_prefix_[i] + x * x;
    }

    fftwf_execute_dft_r2c(forward_.get(), frame_buffer_.data, frame_spectrum_.data);
    fftwf_execute_dft_r2c(forward_.get(), head_buffer_.data, head_spectrum_.data);
    // conj(head) * frame: correlation r(t) = sum_j head[j] frame[j + t], no wrap for t <= max_lag
    // because the FFT is at least window + max_lag long.
    for (std::size_t k = 0; k < frame_spectrum_.size; ++k) {
      const float ar = head_spectrum_.data[k][0], ai = head_spectrum_.data[k][1];
      const float br = frame_spectrum_.data[k][0], bi = frame_spectrum_.data[k][1];
      frame_spectrum_.data[k][0] = ar * br + ai * bi;
      frame_spectrum_.data[k][1] = ar * bi - ai * br;
    }
    fftwf_execute_dft_c2r(inverse_.get(), frame_spectrum_.data, correlation_.data);

    const double inverse_size = 1.0 / fft_size_;
    const double e0 = energy_prefix_[window_];
    double running = 0.0;
    cmnd_[0] = 1.0f;
    for (int lag = 1; lag <= max_lag_ + 1; ++lag) {
      const double e_lag = energy_prefix_[lag + window_] - energy_prefix_[lag];
      const double d = std::max(0.0, e0 + e_lag - 2.0 * correlation_.data[lag] * inverse_size);
      running += d;
      cmnd_[lag] = running > 0.0 ? static_cast<float>(d * lag / running) : 1.0f;
    }

    // Absolute threshold: the first dip below it, followed down to its local minimum; otherwise
    // the global minimum, reported as unvoiced.
    int best = -1;
    for (int lag = min_lag_; lag <= max_lag_; ++lag) {
      if (cmnd_[lag] < threshold_) {
        while (lag + 1 <= max_lag_ && cmnd_[lag + 1] < cmnd_[lag]) ++lag;
        best = lag;
        break;
      }
    }
    PitchEstimate result;
    if (best < 0) {
      float lowest = 1.0f;
      for (int lag = min_lag_; lag <= max_lag_; ++lag) lowest = std::min(lowest, cmnd_[lag]);
      result.voicing = std::clamp(1.0f - lowest, 0.0f, 1.0f);
      return result;
    }
    double refined = best;
    const double a = cmnd_[best - 1], b = cmnd_[best], c = cmnd_[best + 1];
    const double curvature = a - 2.0 * b + c;
    if (curvature > 0.0) {
      const double shift = 0.5 * (a - c) / curvature;
      if (std::abs(shift) < 1.0) refined += shift;
    }
    result.f0 = static_cast<float>(sample_rate_ / refined);
    result.voicing = std::clamp(1.0f - cmnd_[best], 0.0f, 1.0f);
    return result;
  }

 private:
  int sample_rate_;
  int min_lag_;
  int max_lag_;
  int window_;
  int frame_;
  int fft_size_;
  float threshold_;
  FftwBuffer<float> frame_buffer_;
  FftwBuffer<float> head_buffer_;
  FftwBuffer<fftwf_complex> frame_spectrum_;
  FftwBuffer<fftwf_complex> head_spectrum_;
  FftwBuffer<float> correlation_;
  FftwPlan forward_;
  FftwPlan inverse_;
  std::vector<double> energy_prefix_;
  std::vector<float> cmnd_;
};

NormalizationStats frame_stats(const std::vector<float>& values, int frames, int dims) {
  NormalizationStats stats;
  stats.mean.assign(static_cast<std::size_t>(dims), 0.0f);
  stats.stddev.assign(static_cast<std::size_t>(dims), 1.0f);
  if (frames == 0) return stats;
  std::vector<double> sum(static_cast<std::size_t>(dims), 0.0), sum_sq(sum);
  for (int f = 0; f < frames; ++f)
    for (int d = 0; d < dims; ++d) {
      const double v = values[static_cast<std::size_t>(f) * dims + d];
      sum[d] += v;
      sum_sq[d] += v * v;
    }
  for (int d = 0; d < dims; ++d) {
    const double mean = sum[d] / frames;
    const double variance = std::max(0.0, sum_sq[d] / frames - mean * mean);
    stats.mean[d] = static_cast<float>(mean);
    stats.stddev[d] = std::max(kStddevFloor, static_cast<float>(std::sqrt(variance)));
  }
  return stats;
}

int frames_for(double seconds, double rate) {
  return std::max(1, static_cast<int>(std::lround(seconds * rate)));
}

// Peak-picked onsets on the internal-rate onset envelope.
std::vector<Seconds> pick_onsets(const std::vector<float>& flux, const std::vector<float>& loud,
                                 double rate, Seconds start_time) {
  std::vector<Seconds> onsets;
  const int n = static_cast<int>(flux.size());
  const int max_half = frames_for(kOnsetMaxWindow, rate);
  const int mean_half = frames_for(kOnsetMeanWindow, rate);
  const int gap = frames_for(kOnsetMinGap, rate);
  std::vector<double> prefix(static_cast<std::size_t>(n) + 1, 0.0);
  for (int j = 0; j < n; ++j) prefix[j + 1] = prefix[j] + flux[j];
  int last = -gap - 1;
  for (int j = 1; j < n; ++j) {
    const float value = flux[j];
    if (value <= 0.0f || j - last < gap) continue;
    bool is_max = true;
    for (int q = std::max(0, j - max_half); q <= std::min(n - 1, j + max_half) && is_max; ++q)
      if (flux[q] > value) is_max = false;
    if (!is_max) continue;
    const int lo = std::max(0, j - mean_half), hi = std::min(n, j + mean_half + 1);
    const double mean = (prefix[hi] - prefix[lo]) / (hi - lo);
    if (value < mean + kOnsetDelta) continue;
    // The onset's sound must rise above silence within the window that follows it.
    bool audible = false;
    for (int q = j; q <= std::min(n - 1, j + max_half) && !audible; ++q) audible = loud[q] != 0.0f;
    if (!audible) continue;
    onsets.push_back(start_time + j / rate);
    last = j;
  }
  return onsets;
}

std::vector<double> hann_smooth(const std::vector<double>& values, int half) {
  std::vector<double> kernel(static_cast<std::size_t>(2 * half + 1));
  for (int i = -half; i <= half; ++i)
    kernel[i + half] = 0.5 + 0.5 * std::cos(std::numbers::pi * i / (half + 1));
  const int n = static_cast<int>(values.size());
  std::vector<double> out(values.size());
  for (int j = 0; j < n; ++j) {
    double sum = 0.0, weight = 0.0;
    for (int i = std::max(-half, -j); i <= std::min(half, n - 1 - j); ++i) {
      sum += kernel[i + half] * values[j + i];
      weight += kernel[i + half];
    }
    out[j] = sum / weight;
  }
  return out;
}

struct AccentInputs {
  std::vector<double> intensity_db;  // per internal frame
  std::vector<float> f0;             // per internal frame (from the nearest output frame)
  double rate = 0.0;
  Seconds start_time = 0.0;
};

std::vector<Accent> pick_accents(const AccentInputs& in) {
  std::vector<Accent> accents;
  const int n = static_cast<int>(in.intensity_db.size());
  if (n < 3) return accents;
  const auto smooth = hann_smooth(in.intensity_db, frames_for(kAccentSmoothWindow, in.rate));

  double loudest = -1e30;
  std::vector<float> voiced_f0;
  for (int j = 0; j < n; ++j)
    if (in.f0[j] > 0.0f) {
      loudest = std::max(loudest, smooth[j]);
      voiced_f0.push_back(in.f0[j]);
    }
  if (voiced_f0.empty()) return accents;
  std::nth_element(voiced_f0.begin(), voiced_f0.begin() + voiced_f0.size() / 2, voiced_f0.end());
  const double median_f0 = voiced_f0[voiced_f0.size() / 2];
  const double floor_db = std::max(kSilenceDbfs, loudest - kAccentRangeDb);
  const int gap = frames_for(kAccentMinGap, in.rate);

  struct Nucleus {
    int frame;
    double level;
  };
  std::vector<Nucleus> nuclei;
  double dip = 1e30;  // lowest smoothed level since the last kept nucleus
  bool unvoiced_since = false;
  for (int j = 1; j + 1 < n; ++j) {
    dip = std::min(dip, smooth[j]);
    if (in.f0[j] <= 0.0f) unvoiced_since = true;
    const bool peak = smooth[j] >= smooth[j - 1] && smooth[j] > smooth[j + 1];
    if (!peak || in.f0[j] <= 0.0f || smooth[j] < floor_db) continue;
    if (nuclei.empty()) {
      nuclei.push_back({j, smooth[j]});
    } else {
      Nucleus& previous = nuclei.back();
      const bool separated = unvoiced_since || smooth[j] - dip >= kAccentMinDipDb;
      if (separated && j - previous.frame >= gap) {
        nuclei.push_back({j, smooth[j]});
      } else if (smooth[j] > previous.level) {
        previous = {j, smooth[j]};  // one syllable: keep its loudest point
      } else {
        continue;
      }
    }
    dip = smooth[j];
    unvoiced_since = false;
  }

  double strongest = 0.0;
  std::vector<double> raw;
  for (const auto& nucleus : nuclei) {
    const double semitones = 12.0 * std::log2(in.f0[nucleus.frame] / median_f0);
    // Level above the weakest level a nucleus may have, so that strengths spread over [0, 1]
    // instead of crowding near 1 on a 50 dB pedestal.
    const double value = (nucleus.level - floor_db) + kAccentMinDipDb +
                         kAccentDbPerSemitone * std::max(0.0, semitones);
    raw.push_back(value);
    strongest = std::max(strongest, value);
  }
  for (std::size_t i = 0; i < nuclei.size(); ++i)
    accents.push_back({in.start_time + nuclei[i].frame / in.rate,
                       strongest > 0.0 ? static_cast<float>(raw[i] / strongest) : 0.0f});
  return accents;
}

}  // namespace

Features extract_features(const AudioBuffer& audio, const FeatureOptions& options) {
  validate(options, audio.sample_rate);

  Features out;
  out.fps = options.fps;
  out.start_time = options.start_time;
  out.n_mels = options.n_mels;
  out.n_mfcc = options.n_mfcc;
  // One NaN would poison every frame whose window covers it; buffers from load_audio are already
  // clean, so the copy is only made for buffers built elsewhere.
  std::vector<float> cleaned;
  const bool all_finite = std::all_of(audio.samples.begin(), audio.samples.end(),
                                      [](float x) { return std::isfinite(x); });
  if (!all_finite) {
    cleaned = audio.samples;
    for (float& x : cleaned)
      if (!std::isfinite(x)) x = 0.0f;
  }
  const std::vector<float>& samples = all_finite ? audio.samples : cleaned;
  const int sr = audio.sample_rate;
  const int n_mels = options.n_mels;
  const int n_mfcc = options.n_mfcc;

  if (samples.empty()) {
    out.log_mel_stats = frame_stats(out.log_mel, 0, n_mels);
    out.mfcc_stats = frame_stats(out.mfcc, 0, n_mfcc);
    return out;
  }

  // floor(duration * fps) + 1 frames; the epsilon keeps an exact product (10 s at 30 fps = 300)
  // from losing its last frame to rounding in duration().
  const double frames_exact = audio.duration() * options.fps;
  if (frames_exact + 1.0 > static_cast<double>(std::numeric_limits<int>::max() / 4))
    fail("extract_features: {:.0f} frames is too many", frames_exact);
  const int frame_count = static_cast<int>(std::floor(frames_exact + 1e-9)) + 1;
  out.frame_count = frame_count;

  const int window = std::max(2, static_cast<int>(std::lround(options.window_seconds * sr)));
  const int fft_size = next_power_of_two(window);
  const int bins = fft_size / 2 + 1;
  const double hop = sr / options.fps;  // samples per output frame, not necessarily integral
  const int sub = std::max(1, static_cast<int>(std::ceil(hop / (kMaxHopOverWindow * window))));
  const double internal_rate = options.fps * sub;
  const double internal_hop = sr / internal_rate;
  const int internal_count = (frame_count - 1) * sub + 1;
  auto centre_of = [&](int internal_frame) {
    return static_cast<long long>(std::llround(internal_frame * internal_hop));
  };

  // Periodic Hann; the spectrum is scaled by 1 / sum(w)^2 so a sine's peak bin reads A^2 / 4
  // whatever the window length.
  std::vector<float> hann(static_cast<std::size_t>(window));
  double window_sum = 0.0, window_sum_sq = 0.0;
  for (int i = 0; i < window; ++i) {
    hann[i] = static_cast<float>(0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * i / window));
    window_sum += hann[i];
    window_sum_sq += static_cast<double>(hann[i]) * hann[i];
  }
  const auto spectrum_scale = static_cast<float>(1.0 / (window_sum * window_sum));

  FftwBuffer<float> fft_in(static_cast<std::size_t>(fft_size));
  FftwBuffer<fftwf_complex> fft_out(static_cast<std::size_t>(bins));
  FftwPlan plan = plan_forward(fft_size, fft_in.data, fft_out.data);
  const MelFilterbank filterbank(n_mels, fft_size, sr, options.mel_fmin, options.mel_fmax);
  const auto dct = dct_matrix(n_mfcc, n_mels);

  const double silence_rms = amplitude_from_db(kSilenceDbfs);
  const float onset_log_floor = std::log(kOnsetPowerFloor);

  out.log_mel.resize(static_cast<std::size_t>(frame_count) * n_mels);
  out.mfcc.resize(static_cast<std::size_t>(frame_count) * n_mfcc);
  out.rms.resize(static_cast<std::size_t>(frame_count));
  out.f0.assign(static_cast<std::size_t>(frame_count), 0.0f);
  out.voicing.assign(static_cast<std::size_t>(frame_count), 0.0f);
  out.onset_strength.assign(static_cast<std::size_t>(frame_count), 0.0f);

  std::vector<float> frame(static_cast<std::size_t>(window));
  std::vector<float> power(static_cast<std::size_t>(bins));
  std::vector<float> mel(static_cast<std::size_t>(n_mels));
  std::vector<float> onset_mel(static_cast<std::size_t>(n_mels));
  std::vector<float> previous_onset_mel(static_cast<std::size_t>(n_mels), onset_log_floor);
  std::vector<float> flux(static_cast<std::size_t>(internal_count), 0.0f);
  std::vector<float> loud(static_cast<std::size_t>(internal_count), 0.0f);
  AccentInputs accent_inputs;
  accent_inputs.intensity_db.resize(static_cast<std::size_t>(internal_count));
  accent_inputs.f0.resize(static_cast<std::size_t>(internal_count));
  accent_inputs.rate = internal_rate;
  accent_inputs.start_time = options.start_time;

  for (int j = 0; j < internal_count; ++j) {
    const long long begin = centre_of(j) - window / 2;
    copy_padded(samples, begin, window, frame.data());
    for (int i = 0; i < window; ++i) fft_in.data[i] = frame[i] * hann[i];
    const double weighted_energy = sum_of_squares(fft_in.data, window);
    fftwf_execute_dft_r2c(plan.get(), fft_in.data, fft_out.data);
    for (int k = 0; k < bins; ++k) {
      const float re = fft_out.data[k][0], im = fft_out.data[k][1];
      power[k] = (re * re + im * im) * spectrum_scale;
    }
    filterbank.apply(power.data(), mel.data());

    const double weighted_rms = std::sqrt(weighted_energy / window_sum_sq);
    loud[j] = weighted_rms >= silence_rms ? 1.0f : 0.0f;
    accent_inputs.intensity_db[j] = 20.0 * std::log10(std::max(weighted_rms, 1e-5));

    float rise = 0.0f;
    const bool is_output = j % sub == 0;
    float* log_mel =
        is_output ? out.log_mel.data() + static_cast<std::size_t>(j / sub) * n_mels : mel.data();
    for (int b = 0; b < n_mels; ++b) {
      const float value = std::log(std::max(mel[b], kPowerFloor));
      log_mel[b] = value;
      onset_mel[b] = std::max(value, onset_log_floor);
      if (j > 0) rise += std::max(0.0f, onset_mel[b] - previous_onset_mel[b]);
    }
    std::swap(onset_mel, previous_onset_mel);
    flux[j] = rise / static_cast<float>(n_mels);
  }

  // Output frames: MFCC, RMS of the (unweighted) analysis window, pitch, onset envelope.
  Yin yin(sr, options);
  for (int i = 0; i < frame_count; ++i) {
    const float* log_mel = out.log_mel.data() + static_cast<std::size_t>(i) * n_mels;
    float* mfcc = out.mfcc.data() + static_cast<std::size_t>(i) * n_mfcc;
    for (int k = 0; k < n_mfcc; ++k) {
      const float* row = dct.data() + static_cast<std::size_t>(k) * n_mels;
      float sum = 0.0f;
      for (int m = 0; m < n_mels; ++m) sum += row[m] * log_mel[m];
      mfcc[k] = sum;
    }

    const long long centre = centre_of(i * sub);
    copy_padded(samples, centre - window / 2, window, frame.data());
    const double rms = std::sqrt(sum_of_squares(frame.data(), window) / window);
    out.rms[i] = static_cast<float>(rms);
    if (rms >= silence_rms) {
      const PitchEstimate pitch = yin.estimate(samples, centre);
      out.f0[i] = pitch.f0;
      out.voicing[i] = pitch.voicing;
    }

    // Internal frames [i*sub - sub/2, i*sub - sub/2 + sub) belong to output frame i.
    const int first = std::max(0, i * sub - sub / 2);
    const int last = std::min(internal_count, i * sub - sub / 2 + sub);
    float strength = 0.0f;
    for (int j = first; j < last; ++j) {
      strength = std::max(strength, flux[j]);
      accent_inputs.f0[j] = out.f0[i];
    }
    out.onset_strength[i] = strength;
  }

  out.onsets = pick_onsets(flux, loud, internal_rate, options.start_time);
  out.accents = pick_accents(accent_inputs);
  out.log_mel_stats = frame_stats(out.log_mel, frame_count, n_mels);
  out.mfcc_stats = frame_stats(out.mfcc, frame_count, n_mfcc);
  return out;
}

}  // namespace orate::audio
