// Retrieval: Viterbi over (node, slot end frame); see retrieval.hpp and docs/motion-db.md.
#include "orate/body/retrieval.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "orate/core/error.hpp"
#include "orate/core/numeric.hpp"
#include "orate/core/log.hpp"

namespace orate::body {
namespace {

constexpr float kInfinity = std::numeric_limits<float>::infinity();
// Below this norm a resampled curve counts as flat (no correlation can be measured).
constexpr double kFlatCurveNorm = 1e-9;
constexpr double kEulerGamma = 0.57721566490153286;
constexpr auto kBins = static_cast<std::size_t>(kRhythmBins);
// A node's bin stands still when its strength is below this fraction of that moving strength.
constexpr double kStillLevel = 0.15;
// Cue and onset times may lie this far outside the speech (rounding).
constexpr double kCueSlackSeconds = 1e-6;
// Samples of the stroke-alignment kernel per speech frame.
constexpr int kOnsetKernelResolution = 4;
// Node strength peaks: local maxima within this many seconds either side that rise above the
// node's mean strength by this fraction of its standard deviation.
constexpr double kPeakHalfWindowSeconds = 0.1;
constexpr double kPeakProminence = 0.3;
constexpr double kPeakSmoothingSeconds = 0.1;
// An envelope-bin stamp that no slot start matches (first slots may start at negative frames).
constexpr int kNoStamp = std::numeric_limits<int>::min();

std::size_t u(int i) { return static_cast<std::size_t>(i); }

void check_options(const RetrievalOptions& o) {
  check_option("retrieval", "lambda_t", o.lambda_t, 0.0, 100.0);
  check_option("retrieval", "lambda_s", o.lambda_s, 0.0, 100.0);
  check_option("retrieval", "lambda_r", o.lambda_r, 0.0, 100.0);
  check_option("retrieval", "temperature", o.temperature, 0.0, 10.0);
  check_option("retrieval", "min_warp", o.min_warp, 0.5, 1.0);
  check_option("retrieval", "max_warp", o.max_warp, 1.0, 2.0);
  check_option("retrieval", "warp_steps", o.warp_steps, 1, 32);
  check_option("retrieval", "beat_weight", o.beat_weight, 0.0, 1.0);
  check_option("retrieval", "level_weight", o.level_weight, 0.0, 1.0);
  check_option("retrieval", "still_weight", o.still_weight, 0.0, 1.0);
  check_option("retrieval", "repeat_seconds", o.repeat_seconds, 0.0, 60.0);
  check_option("retrieval", "max_stroke_shift_seconds", o.max_stroke_shift_seconds, 0.0, 0.5);
  check_option("retrieval", "beat_sigma_seconds", o.beat_sigma_seconds, 0.0, 1.0, true);
  check_option("retrieval", "min_pause_seconds", o.min_pause_seconds, 0.0, 10.0);
  check_option("retrieval", "max_lead_seconds", o.max_lead_seconds, 0.0, 2.0);
  check_option("retrieval", "stroke_tolerance_seconds", o.stroke_tolerance_seconds, 0.0, 10.0,
               true);
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// The centred Gumbel(0, 1) distribution's quantiles at (i + 0.5) / kGumbelTableSize: sampling
// by table lookup keeps two logarithms out of the search's inner loop.
constexpr std::size_t kGumbelTableBits = 12;
constexpr std::size_t kGumbelTableSize = std::size_t{1} << kGumbelTableBits;

const std::array<double, kGumbelTableSize>& gumbel_table() {
  static const std::array<double, kGumbelTableSize> table = [] {
    std::array<double, kGumbelTableSize> t{};
    for (std::size_t i = 0; i < kGumbelTableSize; ++i) {
      const double uniform = (static_cast<double>(i) + 0.5) / static_cast<double>(kGumbelTableSize);
      t[i] = -std::log(-std::log(uniform)) - kEulerGamma;
    }
    return t;
  }();
  return table;
}

// Centred Gumbel(0, 1) sample, a pure function of (seed, node, start, length); `seed_hash` is
// splitmix64(seed).
double gumbel(const std::array<double, kGumbelTableSize>& table, std::uint64_t seed_hash, int node,
              int start, int length) {
  const std::uint64_t key = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(node)) << 40) ^
                            (static_cast<std::uint64_t>(static_cast<std::uint32_t>(start)) << 16) ^
                            static_cast<std::uint64_t>(static_cast<std::uint32_t>(length));
  const std::uint64_t h = splitmix64(seed_hash ^ key);
  return table[static_cast<std::size_t>(h >> (64 - kGumbelTableBits))];
}

// Mean of a piecewise-constant curve over [a, b) (frame units) from its prefix sums.
double integral(const std::vector<double>& cum, const std::vector<double>& values, double x) {
  const auto last = static_cast<double>(values.size());
  x = std::clamp(x, 0.0, last);
  const auto i = static_cast<std::size_t>(x);
  if (i >= values.size()) return cum.back();
  return cum[i] + (x - static_cast<double>(i)) * values[i];
}

void bin_means(const std::vector<double>& cum, const std::vector<double>& values, double start,
               double length, std::array<double, kBins>& out) {
  const double width = length / static_cast<double>(kBins);
  double previous = integral(cum, values, start);
  for (std::size_t k = 0; k < kBins; ++k) {
    const double next = integral(cum, values, start + width * static_cast<double>(k + 1));
    out[k] = (next - previous) / width;
    previous = next;
  }
}

std::vector<double> prefix_sums(const std::vector<double>& values) {
  std::vector<double> cum(values.size() + 1, 0.0);
  for (std::size_t i = 0; i < values.size(); ++i) cum[i + 1] = cum[i] + values[i];
  return cum;
}

// Centres `bins` in place; returns their norm.
double centre(std::array<double, kBins>& bins, double& mean) {
  mean = std::accumulate(bins.begin(), bins.end(), 0.0) / static_cast<double>(kBins);
  double norm = 0.0;
  for (double& b : bins) {
    b -= mean;
    norm += b * b;
  }
  return std::sqrt(norm);
}

// The pauses less each gesture's way to its stroke (from the start of a slot that performs a
// cue to the stroke; each piece left at least `shortest` long): a gesture prepared in the silence
// before its word is meant motion, not idle (calmed, its preparation would lag and the resume
// jerk into its stroke). `strokes` holds each node's stroke time.
std::vector<Pause> outside_preparations(const std::vector<Pause>& pauses,
                                        const std::vector<PlannedNode>& nodes,
                                        const std::vector<double>& strokes, double shortest) {
  std::vector<Pause> out;
  for (const Pause& pause : pauses) {
    double start = pause.start_seconds;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const PlannedNode& p = nodes[i];
      if (!p.cue || strokes[i] <= start || p.start_seconds >= pause.end_seconds) continue;
      if (p.start_seconds - start >= shortest) out.push_back({start, p.start_seconds});
      start = strokes[i];
    }
    if (pause.end_seconds - start >= shortest) out.push_back({start, pause.end_seconds});
  }
  return out;
}

struct Cue {
  double time = 0.0;  // seconds
  std::optional<text::SemanticKind> kind;  // nullopt: falls back to a beat node
  std::size_t index = 0;  // into RetrievalInput::cues
};

struct SlotCost {
  double semantic = 0.0, rhythm = 0.0;
  std::optional<std::size_t> cue;
  std::optional<double> anchor;  // the stroke's speech frame when anchored
};

class Search {
 public:
  Search(const MotionDatabase& db, const RetrievalInput& input, const RetrievalOptions& options)
      : db_(db), options_(options) {
    fps_ = db.frame_rate;
    node_count_ = static_cast<int>(db.nodes.size());
    speech_frames_ = std::max(1, static_cast<int>(std::lround(input.duration_seconds * fps_)));
    duration_ = input.duration_seconds;
    sigma_ = db.report.sigma > 0.0 ? db.report.sigma : 1.0;
    // A continuation starts where the previous plan ended: no lead.
    lead_frames_ = options.start_node
                       ? 0
                       : static_cast<int>(std::lround(options.max_lead_seconds * fps_));
    prepare_lengths();
    prepare_envelope(input.onset_envelope);
    prepare_onsets(input.onsets);
    prepare_nodes();
    prepare_cues(input.cues);
  }

  // The plan; with options.start_node, its first slot on an edge out of that node when such a
  // path exists, else unconstrained (a warning).
  RetrievalPlan run();
  std::vector<Pause> pauses() const;

 private:
  void prepare_lengths();
  void prepare_envelope(const std::vector<float>& envelope);
  void prepare_onsets(const std::vector<double>& onsets);
  void prepare_nodes();
  // The speech frame nearest to `frame` that holds an onset (has_onsets_ only).
  double nearest_onset(double frame) const {
    const double x = frame * kOnsetKernelResolution;
    const auto i = static_cast<std::size_t>(std::clamp(std::lround(x), 0l, static_cast<long>(nearest_onset_.size()) - 1));
    return nearest_onset_[i];
  }
  // The stroke's speech frame moved towards `target` as far as the shift and warp bounds allow
  // (the uniform one when the node's stroke is its first or last frame).
  double anchored_stroke(const MotionNode& n, int start, int length, double target) const {
    const double frames = n.frame_count(), stroke = n.stroke_frame;
    const double scale = length / frames;
    const double uniform = start + stroke * scale;
    if (stroke <= 0.0 || stroke >= frames - 1) return uniform;
    const double low_warp = options_.min_warp / kAnchorWarpSlack;
    const double high_warp = options_.max_warp * kAnchorWarpSlack;
    const double shift = options_.max_stroke_shift_seconds * fps_;
    const double end = start + frames * scale;
    const double lo = std::max({uniform - shift, start + stroke * low_warp, end - (frames - stroke) * high_warp});
    const double hi = std::min({uniform + shift, start + stroke * high_warp, end - (frames - stroke) * low_warp});
    return lo > hi ? uniform : std::clamp(target, lo, hi);
  }
  // Speech frame of node frame q under a stroke anchor (speech frame `anchor`).
  static double anchored_frame(const MotionNode& n, int start, int length, double anchor, double q) {
    const double frames = n.frame_count(), stroke = n.stroke_frame;
    const double end = start + static_cast<double>(length);
    return q <= stroke ? start + (anchor - start) * q / stroke
                       : anchor + (end - anchor) * (q - stroke) / (frames - stroke);
  }
  // Stroke alignment kernel at speech frame `frame` (fractional), in [0, 1]; 0 before the
  // speech (a first slot's lead).
  double onset_kernel(double frame) const {
    if (frame < 0.0) return 0.0;
    const double x = frame * kOnsetKernelResolution;
    const auto i = static_cast<std::size_t>(std::clamp(std::lround(x), 0l, static_cast<long>(onset_kernel_.size()) - 1));
    return onset_kernel_[i];
  }
  void prepare_cues(const std::vector<SemanticCue>& cues);
  // The Viterbi search; `continued`: the first slot enters over an edge out of
  // options_.start_node (nullopt when no such path covers the speech).
  std::optional<RetrievalPlan> search(bool continued);
  // Whether the last node of n's kind on the best path into a slot starting at frame s from node
  // `from`, in the slots ending within repeat_seconds before s, was of n's gesture variant.
  bool repeats_variant(int n, int s, int from, const std::vector<int>& best_length,
                       const std::vector<int>& enter_from) const {
    if (!(options_.repeat_seconds > 0.0) || !db_.nodes[u(n)].kind) return false;
    const int window = static_cast<int>(std::lround(options_.repeat_seconds * fps_));
    const auto at = [this](int frame, int node) { return u(frame) * u(node_count_) + u(node); };
    int end = s, node = from;
    while (node >= 0 && end > 0 && s - end <= window) {
      if (db_.nodes[u(node)].kind == db_.nodes[u(n)].kind) return variant_[u(node)] == variant_[u(n)];
      const int start = end - best_length[at(end, node)];
      if (start <= 0) break;
      node = enter_from[at(start, node)];
      end = start;
    }
    return false;
  }
  SlotCost slot_cost(int node, int start, int length);
  double weighted(const SlotCost& c, int start, int length) const {
    // Rhythm cost per second of slot, so that long nodes gain nothing by covering more time.
    double total = options_.lambda_s * c.semantic + options_.lambda_r * c.rhythm * length / fps_;
    const int end = start + length;
    if (end > speech_frames_)
      total += kOverrunCost * static_cast<double>(end - speech_frames_) / static_cast<double>(length);
    return total;
  }
  double edge_cost(int from, int to) const {
    for (const MotionEdge& e : db_.out_edges(from))
      if (e.to == to) return static_cast<double>(e.cost) / sigma_;
    fail("retrieval: internal error: no edge {} -> {}", from, to);
  }

  const MotionDatabase& db_;
  const RetrievalOptions& options_;
  double fps_ = 30.0, duration_ = 0.0, sigma_ = 1.0;
  int node_count_ = 0, speech_frames_ = 0, max_length_ = 0;
  int lead_frames_ = 0;  // how far before the speech the first slot may start
  std::vector<std::vector<int>> lengths_;  // per node: slot lengths in frames
  std::vector<double> envelope_, envelope_cum_;
  double silence_level_ = 0.0;
  bool any_sound_ = false, has_envelope_ = false;
  std::vector<std::array<double, kBins>> node_bins_;  // centred, unit norm (or zero: flat)
  std::vector<double> onset_kernel_;         // kOnsetKernelResolution samples per speech frame
  std::vector<double> nearest_onset_;        // same samples: the nearest onset, speech frames
  bool has_onsets_ = false;
  std::vector<std::vector<double>> node_peaks_;  // per node: strength peak frames (node-local)
  std::vector<double> idle_cost_;
  std::vector<int> variant_;  // per node: its gesture (gesture_variant of its take), as an id
  std::vector<std::array<double, kBins>> node_levels_;  // per node: strength bins / nodes' mean
  double envelope_level_ = 1.0;            // mean envelope over the speech's sounding frames
  std::vector<Cue> cues_;  // sorted by time
  // Envelope bins of the slot [stamp_start_, + L) per length L (shared by all nodes).
  std::vector<int> envelope_stamp_;
  std::vector<std::array<double, kBins>> envelope_bins_;
  std::vector<double> envelope_norm_, envelope_mean_;
};

void Search::prepare_lengths() {
  lengths_.resize(u(node_count_));
  const int steps = options_.warp_steps;
  for (int n = 0; n < node_count_; ++n) {
    const int frames = db_.nodes[u(n)].frame_count();
    if (frames <= 0) fail("retrieval: database node {} has no frames", n);
    std::vector<int>& lengths = lengths_[u(n)];
    for (int i = 0; i < steps; ++i) {
      const double warp = steps == 1 ? 1.0
                                     : options_.min_warp *
                                           std::pow(options_.max_warp / options_.min_warp,
                                                    static_cast<double>(i) / (steps - 1));
      int length = static_cast<int>(std::lround(frames * warp));
      // Rounding must not leave the bounds (short nodes).
      while (length > 1 && static_cast<double>(length) / frames > options_.max_warp + 1e-9) --length;
      while (static_cast<double>(length) / frames < options_.min_warp - 1e-9) ++length;
      lengths.push_back(std::max(1, length));
    }
    std::sort(lengths.begin(), lengths.end());
    lengths.erase(std::unique(lengths.begin(), lengths.end()), lengths.end());
    max_length_ = std::max(max_length_, lengths.back());
  }
}

void Search::prepare_envelope(const std::vector<float>& envelope) {
  if (!envelope.empty()) {
    const int difference = static_cast<int>(envelope.size()) - speech_frames_;
    if (std::abs(difference) > kEnvelopeLengthSlackFrames)
      fail("retrieval: onset envelope has {} frames, the speech {} ({:.3f} s at {} fps)",
           envelope.size(), speech_frames_, duration_, fps_);
  }
  envelope_.assign(u(speech_frames_ + max_length_), 0.0);
  double sum = 0.0;
  for (std::size_t i = 0; i < envelope.size(); ++i) {
    const float v = envelope[i];
    if (!std::isfinite(v) || v < 0.0f)
      fail("retrieval: onset envelope value {} at frame {} is negative or not finite", v, i);
    if (i < u(speech_frames_)) {
      envelope_[i] = v;
      sum += v;
    }
  }
  has_envelope_ = !envelope.empty();
  envelope_cum_ = prefix_sums(envelope_);
  const double mean = sum / speech_frames_;
  any_sound_ = mean > 0.0;
  silence_level_ = kSilenceFraction * mean;
  // The mean over the frames that are not silent: what a node of average strength matches.
  double sounding = 0.0;
  int sounding_frames = 0;
  for (int f = 0; f < speech_frames_; ++f)
    if (envelope_[u(f)] >= silence_level_) {
      sounding += envelope_[u(f)];
      ++sounding_frames;
    }
  envelope_level_ = sounding_frames > 0 && sounding > 0.0 ? sounding / sounding_frames : 1.0;
  envelope_stamp_.assign(u(max_length_ + 1), kNoStamp);
  envelope_bins_.resize(u(max_length_ + 1));
  envelope_norm_.assign(u(max_length_ + 1), 0.0);
  envelope_mean_.assign(u(max_length_ + 1), 0.0);
}

void Search::prepare_onsets(const std::vector<double>& onsets) {
  std::vector<double> sorted;
  for (double t : onsets) {
    if (!std::isfinite(t) || t < -kCueSlackSeconds || t > duration_ + kCueSlackSeconds)
      fail("retrieval: onset at {} s is outside the speech [0, {}] s", t, duration_);
    sorted.push_back(t);
  }
  std::sort(sorted.begin(), sorted.end());
  has_onsets_ = !sorted.empty() && options_.beat_weight > 0.0;
  if (!has_onsets_) return;
  const std::size_t samples = u(speech_frames_ + max_length_ + 1) * kOnsetKernelResolution;
  onset_kernel_.assign(samples, 0.0);
  nearest_onset_.assign(samples, 0.0);
  const double sigma = options_.beat_sigma_seconds;
  for (std::size_t i = 0; i < samples; ++i) {
    const double t = static_cast<double>(i) / (kOnsetKernelResolution * fps_);
    const auto next = std::lower_bound(sorted.begin(), sorted.end(), t);
    double d = std::numeric_limits<double>::infinity();
    if (next != sorted.end()) d = *next - t;
    if (next != sorted.begin()) d = std::min(d, t - *std::prev(next));
    onset_kernel_[i] = std::exp(-0.5 * (d / sigma) * (d / sigma));
    const double nearest = next == sorted.end() ? *std::prev(next)
                           : next == sorted.begin() || *next - t < t - *std::prev(next)
                               ? *next
                               : *std::prev(next);
    nearest_onset_[i] = nearest * fps_;
  }
}

void Search::prepare_nodes() {
  std::vector<std::string> names;
  variant_.resize(u(node_count_));
  for (int n = 0; n < node_count_; ++n) {
    const std::string name = gesture_variant(db_.takes[u(db_.nodes[u(n)].take)].source);
    const auto it = std::find(names.begin(), names.end(), name);
    variant_[u(n)] = static_cast<int>(it - names.begin());
    if (it == names.end()) names.push_back(name);
  }
  node_peaks_.resize(u(node_count_));
  const int half = std::max(1, static_cast<int>(std::lround(kPeakHalfWindowSeconds * fps_)));
  const int smooth = static_cast<int>(std::lround(kPeakSmoothingSeconds * fps_ / 2));
  for (int n = 0; n < node_count_; ++n) {
    // Peaks of the strength smoothed over about 0.1 s, as the evaluation finds strokes.
    const auto raw = db_.node_strength(n);
    const int frames = static_cast<int>(raw.size());
    const std::vector<float> curve = moving_average<float>(raw, smooth);
    double mean = 0.0, square = 0.0;
    for (float v : curve) {
      mean += v;
      square += static_cast<double>(v) * v;
    }
    mean /= frames;
    const double deviation = std::sqrt(std::max(0.0, square / frames - mean * mean));
    for (int f = 0; f < frames; ++f) {
      const float v = curve[u(f)];
      if (v < mean + kPeakProminence * deviation) continue;
      bool peak = true;
      for (int g = std::max(0, f - half); g <= std::min(frames - 1, f + half) && peak; ++g)
        peak = curve[u(g)] < v || (curve[u(g)] == v && g >= f);
      if (peak) node_peaks_[u(n)].push_back(f);
    }
  }
  node_bins_.resize(u(node_count_));
  idle_cost_.resize(u(node_count_));
  node_levels_.resize(u(node_count_));
  double average = 0.0;
  for (const MotionNode& node : db_.nodes) average += node.mean_strength;
  average /= node_count_;
  const double moving = moving_strength(db_);
  for (int n = 0; n < node_count_; ++n) {
    const auto curve = db_.node_strength(n);
    const std::vector<double> values(curve.begin(), curve.end());
    std::array<double, kBins>& bins = node_bins_[u(n)];
    bin_means(prefix_sums(values), values, 0.0, static_cast<double>(values.size()), bins);
    node_levels_[u(n)] = bins;
    if (moving > 0.0)
      for (double& b : node_levels_[u(n)]) b /= moving;
    double mean = 0.0;
    const double norm = centre(bins, mean);
    for (double& b : bins) b = norm > kFlatCurveNorm ? b / norm : 0.0;
    idle_cost_[u(n)] = silent_slot_cost(db_.nodes[u(n)].mean_strength, average, moving);
  }
}

void Search::prepare_cues(const std::vector<SemanticCue>& cues) {
  std::array<bool, text::kSemanticKindCount> present{};
  for (const MotionNode& node : db_.nodes)
    if (node.kind && *node.kind != text::SemanticKind::clip) present[u(static_cast<int>(*node.kind))] = true;
  for (std::size_t i = 0; i < cues.size(); ++i) {
    const SemanticCue& cue = cues[i];
    if (!std::isfinite(cue.stroke_time) || cue.stroke_time < -kCueSlackSeconds ||
        cue.stroke_time > duration_ + kCueSlackSeconds)
      fail("retrieval: semantic cue {} ({}) has stroke time {} s outside the speech [0, {}] s", i,
           text::to_string(cue.kind), cue.stroke_time, duration_);
    Cue c;
    c.time = std::clamp(cue.stroke_time, 0.0, duration_);
    c.index = i;
    if (cue.kind != text::SemanticKind::clip && present[u(static_cast<int>(cue.kind))]) {
      c.kind = cue.kind;
    } else {
      log::warn("retrieval: the motion database has no '{}' gesture; the cue at {:.2f} s gets a "
                "beat gesture instead", text::to_string(cue.kind), cue.stroke_time);
    }
    cues_.push_back(c);
  }
  std::stable_sort(cues_.begin(), cues_.end(), [](const Cue& a, const Cue& b) { return a.time < b.time; });
}

SlotCost Search::slot_cost(int node, int start, int length) {
  SlotCost cost;
  const MotionNode& n = db_.nodes[u(node)];
  const int end = start + length;
  // Cues whose stroke lies in [start, end) (the last slot also takes a cue at the very end).
  const double begin_time = start / fps_;
  const double end_time = end >= speech_frames_ ? std::numeric_limits<double>::infinity() : end / fps_;
  const auto first = std::lower_bound(cues_.begin(), cues_.end(), begin_time,
                                      [](const Cue& c, double t) { return c.time < t; });
  auto last = first;
  while (last != cues_.end() && last->time < end_time) ++last;
  // The node strokes once: anchored on the cue of its kind that leaves the least cost, every cue
  // of its kind then costs its stroke's mismatch, or kMissedCueCost when further off than the
  // tolerance or after the speech's end (that stroke does not perform its word).
  const double tolerance = options_.stroke_tolerance_seconds;
  const bool anchors = options_.max_stroke_shift_seconds > 0.0;
  const auto mismatch = [&](double stroke, const Cue& cue) {
    const double seconds = std::abs(stroke / fps_ - cue.time);
    return stroke < speech_frames_ && seconds <= tolerance + kCueSlackSeconds
               ? std::optional(seconds)
               : std::nullopt;
  };
  double best = std::numeric_limits<double>::infinity(), best_stroke = 0.0;
  for (auto it = first; it != last; ++it) {
    if (it->kind != n.kind) {
      // A gesture asked for and not performed; a fallback (beat) cue in a semantic gesture's
      // slot costs nothing: the gesture carries the beat.
      if (it->kind) cost.semantic += kMissedCueCost;
      continue;
    }
    // The stroke moved onto this cue as far as the anchor allows.
    const double stroke = anchors ? anchored_stroke(n, start, length, it->time * fps_)
                                  : start + n.stroke_frame * static_cast<double>(length) / n.frame_count();
    double total = 0.0;
    for (auto other = first; other != last; ++other)
      if (other->kind == n.kind) {
        const auto off = mismatch(stroke, *other);
        total += off ? *off / tolerance : kMissedCueCost;
      }
    if (total < best) {
      best = total;
      best_stroke = stroke;
    }
  }
  // The cue the node performs: the nearest to its stroke within the tolerance.
  bool matched = false;
  if (std::isfinite(best)) {
    cost.semantic += best;
    double nearest = std::numeric_limits<double>::infinity();
    for (auto it = first; it != last; ++it) {
      const auto off = it->kind == n.kind ? mismatch(best_stroke, *it) : std::nullopt;
      if (!off || *off >= nearest) continue;
      nearest = *off;
      matched = true;
      cost.cue = it->index;
      if (anchors) cost.anchor = best_stroke;
    }
  }
  if (n.kind && !matched) cost.semantic += kUnrequestedGestureCost;
  // Every slot pays its rhythm as well, one holding cues too (issue 18): judged by the gesture
  // alone, the search played any gesture of the kind however it fitted the speech, and on a mocap
  // database whose semantic takes are long, speech with keywords lost its rhythm (the ZEGGS
  // halves through the facade: strokes z 1.6 against 3.2 with it). In a slot holding cues the
  // stroke stays anchored on its cue, not on the nearest onset.
  const bool cued = std::any_of(first, last, [](const Cue& c) { return c.kind.has_value(); });

  // Rhythm: the envelope's bins over this slot, shared by every node with this slot length.
  if (envelope_stamp_[u(length)] != start) {
    envelope_stamp_[u(length)] = start;
    std::array<double, kBins>& bins = envelope_bins_[u(length)];
    bin_means(envelope_cum_, envelope_, start, length, bins);
    envelope_norm_[u(length)] = centre(bins, envelope_mean_[u(length)]);
  }
  if (!any_sound_ || envelope_mean_[u(length)] < silence_level_) {
    cost.rhythm = idle_cost_[u(node)];
    return cost;
  }
  const double norm = envelope_norm_[u(length)];
  double correlation = 0.0;
  if (norm > kFlatCurveNorm) {
    const std::array<double, kBins>& e = envelope_bins_[u(length)];
    const std::array<double, kBins>& m = node_bins_[u(node)];
    double dot = 0.0;
    for (std::size_t k = 0; k < kBins; ++k) dot += e[k] * m[k];
    correlation = dot / norm;
  }
  const double shape = (1.0 - correlation) / 2.0;
  // Level: the node's strength (relative to the nodes' mean) against the slot's envelope
  // (relative to the speech's sounding mean), bin by bin: loud stretches get strong motion,
  // quiet ones calm motion, and the motion swells and ebbs with the voice.
  const std::array<double, kBins>& e = envelope_bins_[u(length)];
  const std::array<double, kBins>& m = node_levels_[u(node)];
  double squares = 0.0;
  for (std::size_t k = 0; k < kBins; ++k) {
    const double d = m[k] - (e[k] + envelope_mean_[u(length)]) / envelope_level_;
    squares += d * d;
  }
  const double level = std::min(1.0, std::sqrt(squares / kBins) / kLevelScale);
  cost.rhythm = (1.0 - options_.level_weight) * shape + options_.level_weight * level;
  // Stillness while the voice sounds: the share of the slot's sounding bins in which the node
  // stands (below kStillLevel of the database's moving strength).
  int sounding = 0, still = 0;
  for (std::size_t k = 0; k < kBins; ++k)
    if (e[k] + envelope_mean_[u(length)] >= silence_level_) {
      ++sounding;
      still += m[k] < kStillLevel;
    }
  if (sounding > 0)
    cost.rhythm = (1.0 - options_.still_weight) * cost.rhythm +
                  options_.still_weight * static_cast<double>(still) / sounding;
  if (has_onsets_) {
    // Strokes on onsets: the node's peaks, warped into the slot (the stroke anchored on the
    // onset nearest to it).
    const std::vector<double>& peaks = node_peaks_[u(node)];
    double aligned = 0.0;
    const double scale = static_cast<double>(length) / n.frame_count();
    if (options_.max_stroke_shift_seconds > 0.0 && !cued) {
      const double uniform = start + n.stroke_frame * scale;
      const double anchor = anchored_stroke(n, start, length, nearest_onset(uniform));
      if (anchor != uniform) cost.anchor = anchor;
    }
    for (double peak : peaks)
      aligned += onset_kernel(cost.anchor ? anchored_frame(n, start, length, *cost.anchor, peak)
                                          : start + peak * scale);
    const double beat = peaks.empty() ? 1.0 : 1.0 - aligned / static_cast<double>(peaks.size());
    cost.rhythm = (1.0 - options_.beat_weight) * cost.rhythm + options_.beat_weight * beat;
  }
  return cost;
}

RetrievalPlan Search::run() {
  if (options_.start_node) {
    const int from = *options_.start_node;
    if (db_.out_edges(from).empty()) {
      log::warn("retrieval: no motion-graph edge leaves start node {}; the continuation's first "
                "node is unconstrained", from);
    } else if (std::optional<RetrievalPlan> plan = search(true)) {
      return std::move(*plan);
    } else {
      log::warn("retrieval: no path from start node {}'s exits covers {:.3f} s; the "
                "continuation's first node is unconstrained", from, duration_);
    }
  }
  std::optional<RetrievalPlan> plan = search(false);
  if (!plan) fail("retrieval: no path through the motion graph covers {:.3f} s", duration_);
  return std::move(*plan);
}

std::optional<RetrievalPlan> Search::search(bool continued) {
  const int N = node_count_, T = speech_frames_;
  const int last_end = T - 1 + max_length_;
  const auto at = [N](int frame, int node) { return u(frame) * u(N) + u(node); };
  std::vector<float> best(u(last_end + 1) * u(N), kInfinity);
  std::vector<int> best_length(best.size(), 0);
  std::vector<float> enter(u(N), kInfinity);
  std::vector<int> enter_from(u(T) * u(N), -1);
  const bool noisy = options_.temperature > 0.0;
  const auto& table = gumbel_table();
  const std::uint64_t seed_hash = splitmix64(options_.seed);

  for (int s = 0; s < T; ++s) {
    bool any = false;
    if (s == 0 && continued) {
      // A continuation: the first slot joins the previous plan's last node like any slot.
      std::fill(enter.begin(), enter.end(), kInfinity);
      for (const MotionEdge& e : db_.out_edges(*options_.start_node)) {
        const auto c = static_cast<float>(options_.lambda_t * e.cost / sigma_);
        if (c < enter[u(e.to)]) {
          enter[u(e.to)] = c;
          any = true;
        }
      }
    } else if (s == 0) {
      std::fill(enter.begin(), enter.end(), 0.0f);
      any = true;
    } else {
      std::fill(enter.begin(), enter.end(), kInfinity);
      for (int p = 0; p < N; ++p) {
        const float here = best[at(s, p)];
        if (here == kInfinity) continue;
        for (const MotionEdge& e : db_.out_edges(p)) {
          const auto c = static_cast<float>(here + options_.lambda_t * e.cost / sigma_);
          if (c < enter[u(e.to)]) {
            enter[u(e.to)] = c;
            enter_from[at(s, e.to)] = p;
            any = true;
          }
        }
      }
    }
    if (!any) continue;
    // The first slot may start before the speech (by up to lead_frames_): its node is picked up
    // mid-way, so a first word's gesture can be prepared before the word is spoken.
    const int leads = s == 0 ? lead_frames_ : 0;
    for (int n = 0; n < N; ++n) {
      if (enter[u(n)] == kInfinity) continue;
      for (const int length : lengths_[u(n)])
        for (int lead = 0; lead <= leads && lead < length; ++lead) {
          const int start = s - lead;
          SlotCost cost = slot_cost(n, start, length);
          if (cost.cue && s > 0 && repeats_variant(n, s, enter_from[at(s, n)], best_length, enter_from))
            cost.semantic += kRepeatedVariantCost;
          double c = enter[u(n)] + weighted(cost, start, length);
          if (noisy) c -= options_.temperature * gumbel(table, seed_hash, n, start, length);
          const std::size_t slot = at(start + length, n);
          if (static_cast<float>(c) < best[slot]) {
            best[slot] = static_cast<float>(c);
            best_length[slot] = length;
          }
        }
    }
  }

  int end = -1, node = -1;
  float lowest = kInfinity;
  for (int e = T; e <= last_end; ++e)
    for (int n = 0; n < N; ++n)
      if (best[at(e, n)] < lowest) {
        lowest = best[at(e, n)];
        end = e;
        node = n;
      }
  if (node < 0) return std::nullopt;

  struct Step {
    int node, start, length, from;
  };
  std::vector<Step> steps;
  while (true) {
    const int length = best_length[at(end, node)];
    const int start = end - length;
    const int from = start > 0  ? enter_from[at(start, node)]
                     : continued ? *options_.start_node
                                 : -1;
    steps.push_back({node, start, length, from});
    if (start <= 0) break;  // the first slot (which may start before the speech)
    end = start;
    node = from;
  }
  std::reverse(steps.begin(), steps.end());

  RetrievalPlan plan;
  plan.duration_seconds = duration_;
  for (const Cue& c : cues_)
    if (!c.kind) plan.fallback_cues.push_back(c.index);
  std::sort(plan.fallback_cues.begin(), plan.fallback_cues.end());
  for (const Step& step : steps) {
    const int frames = db_.nodes[u(step.node)].frame_count();
    PlannedNode p;
    p.node = step.node;
    p.start_seconds = step.start / fps_;
    const int slot_end = step.start + step.length;
    p.end_seconds = slot_end >= T ? duration_ : slot_end / fps_;
    p.warp = static_cast<double>(step.length) / frames;
    // Recompute the (noise-free) costs of the chosen slot.
    std::fill(envelope_stamp_.begin(), envelope_stamp_.end(), kNoStamp);
    const SlotCost cost = slot_cost(step.node, step.start, step.length);
    p.semantic_cost = cost.semantic;
    p.rhythm_cost = cost.rhythm;
    p.cue = cost.cue;
    if (cost.anchor) p.stroke_seconds = *cost.anchor / fps_;
    // A last node running past the speech plays up to the node frame at its end (following the
    // stroke anchor).
    p.node_frames = slot_end <= T ? frames
                                  : std::clamp(static_cast<int>(std::lround(
                                                   node_time_at(db_, p, T / fps_) * fps_)),
                                               1, frames);
    p.transition_cost = step.from >= 0 ? edge_cost(step.from, step.node) : 0.0;
    plan.total_cost += options_.lambda_t * p.transition_cost + weighted(cost, step.start, step.length);
    plan.nodes.push_back(p);
  }
  std::vector<double> strokes;
  for (const PlannedNode& p : plan.nodes)
    strokes.push_back(planned_time(db_, p, db_.nodes[u(p.node)].stroke_frame));
  plan.pauses = outside_preparations(pauses(), plan.nodes, strokes, options_.min_pause_seconds);
  return plan;
}

std::vector<Pause> Search::pauses() const {
  std::vector<Pause> out;
  if (!has_envelope_) return out;
  if (!any_sound_) return {{0.0, duration_}};
  const int shortest = static_cast<int>(std::ceil(options_.min_pause_seconds * fps_ - 1e-9));
  for (int f = 0; f < speech_frames_;) {
    if (envelope_[u(f)] >= silence_level_) {
      ++f;
      continue;
    }
    int end = f;
    while (end < speech_frames_ && envelope_[u(end)] < silence_level_) ++end;
    if (end - f >= std::max(1, shortest))
      out.push_back({f / fps_, end >= speech_frames_ ? duration_ : end / fps_});
    f = end;
  }
  return out;
}

}  // namespace

double planned_time(const MotionDatabase& db, const PlannedNode& p, double frame) {
  const MotionNode& n = db.nodes.at(u(p.node));
  const double uniform = p.start_seconds + frame / db.frame_rate * p.warp;
  if (!p.stroke_seconds || n.stroke_frame <= 0 || n.stroke_frame >= n.frame_count() - 1)
    return uniform;
  const double stroke = n.stroke_frame, anchor = *p.stroke_seconds;
  const double end = p.start_seconds + n.frame_count() / db.frame_rate * p.warp;
  return frame <= stroke ? p.start_seconds + (anchor - p.start_seconds) * frame / stroke
                         : anchor + (end - anchor) * (frame - stroke) / (n.frame_count() - stroke);
}

double node_time_at(const MotionDatabase& db, const PlannedNode& p, double t) {
  const MotionNode& n = db.nodes.at(u(p.node));
  if (!p.stroke_seconds || n.stroke_frame <= 0 || n.stroke_frame >= n.frame_count() - 1)
    return (t - p.start_seconds) / p.warp;
  const double stroke = n.stroke_frame / db.frame_rate, anchor = *p.stroke_seconds;
  const double frames = n.frame_count() / db.frame_rate;
  const double end = p.start_seconds + frames * p.warp;
  return t <= anchor ? stroke * (t - p.start_seconds) / (anchor - p.start_seconds)
                     : stroke + (frames - stroke) * (t - anchor) / (end - anchor);
}

// The built-in library's lead-ins, tails and idle poses are about half its frames: in the mean
// over all nodes they made every gesture look too strong for speech, and an idle pose the best
// match of it.
double moving_strength(const MotionDatabase& db) {
  std::vector<float> values;
  for (int n = 0; n < static_cast<int>(db.nodes.size()); ++n) {
    const auto curve = db.node_strength(n);
    values.insert(values.end(), curve.begin(), curve.end());
  }
  if (values.empty()) return 0.0;
  std::vector<float> sorted = values;
  const auto at = sorted.begin() + static_cast<std::ptrdiff_t>(0.95 * static_cast<double>(sorted.size() - 1));
  std::nth_element(sorted.begin(), at, sorted.end());
  const double floor = kStillStrengthFraction * *at;
  double sum = 0.0;
  std::size_t count = 0;
  for (float v : values)
    if (v > floor) {
      sum += v;
      ++count;
    }
  return count > 0 ? sum / static_cast<double>(count) : 0.0;
}

std::string gesture_variant(std::string_view source) {
  std::string_view stem = source;
  if (const auto slash = stem.find_last_of('/'); slash != std::string_view::npos) stem.remove_prefix(slash + 1);
  if (const auto dot = stem.find_last_of('.'); dot != std::string_view::npos && dot > 0) stem = stem.substr(0, dot);
  std::size_t digits = 0;
  while (digits < stem.size() && std::isdigit(static_cast<unsigned char>(stem[stem.size() - 1 - digits]))) ++digits;
  if (digits > 0 && digits + 1 < stem.size() && stem[stem.size() - 1 - digits] == '_')
    stem.remove_suffix(digits + 1);
  constexpr std::string_view kBrisk = "_brisk";
  if (stem.size() > kBrisk.size() && stem.substr(stem.size() - kBrisk.size()) == kBrisk)
    stem.remove_suffix(kBrisk.size());
  return std::string(stem);
}

double silent_slot_cost(double mean_strength, double average, double moving) {
  if (!(average > 0.0)) return 0.0;
  return std::min(1.0, std::max(0.0, mean_strength - kCalmStrengthFraction * moving) / (kIdleScale * average));
}

RetrievalPlan retrieve_motion(const MotionDatabase& db, const RetrievalInput& input,
                              const RetrievalOptions& options) {
  if (db.nodes.empty()) fail("retrieval: the motion database has no nodes");
  if (!std::isfinite(input.duration_seconds) || input.duration_seconds <= 0.0)
    fail("retrieval: speech duration {} s is not positive", input.duration_seconds);
  if (!(db.frame_rate > 0.0) || !std::isfinite(db.frame_rate))
    fail("retrieval: the motion database's frame rate {} is not positive", db.frame_rate);
  if (db.edge_offsets.size() != db.nodes.size() + 1)
    fail("retrieval: the motion database's graph has {} edge offsets for {} nodes",
         db.edge_offsets.size(), db.nodes.size());
  check_options(options);
  if (options.start_node &&
      (*options.start_node < 0 || *options.start_node >= static_cast<int>(db.nodes.size())))
    fail("retrieval: start_node {} is outside the motion database's nodes [0, {})",
         *options.start_node, db.nodes.size());
  Search search(db, input, options);
  RetrievalPlan plan = search.run();
  plan.loudness = input.onset_envelope;
  return plan;
}

}  // namespace orate::body
