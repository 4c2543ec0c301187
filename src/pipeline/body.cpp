// The body stage: cues and rhythm envelope from the analysis, retrieval, synthesis, plan JSON.
#include "orate/pipeline/body.hpp"

#include <algorithm>
#include <cmath>

#include "orate/core/error.hpp"
#include "orate/core/log.hpp"
#include "orate/core/numeric.hpp"

namespace orate::pipeline {
namespace {

constexpr double kLoudnessPercentile = 0.95;
constexpr double kLoudnessCap = 2.0;
constexpr double kAccentSigmaSeconds = 0.06;
constexpr double kSmoothingSeconds = 0.1;
constexpr double kSilenceDecibels = 40.0;

std::size_t u(int i) { return static_cast<std::size_t>(i); }

// Seconds and costs to the microsecond, as the rest of the timeline JSON.
double rounded(double x) { return std::round(x * 1e6) / 1e6; }

// Linear interpolation of a per-frame feature at `time` (clamped to its ends).
double sample(const std::vector<float>& values, const audio::Features& features, double time) {
  if (values.empty()) return 0.0;
  const double x = std::clamp((time - features.start_time) * features.fps, 0.0,
                              static_cast<double>(values.size() - 1));
  const auto i = static_cast<std::size_t>(x);
  const std::size_t j = std::min(i + 1, values.size() - 1);
  const double w = x - static_cast<double>(i);
  return values[i] * (1.0 - w) + values[j] * w;
}

// A pronoun (the self and you kinds) is stressed when the strongest prosodic accent on its word
// (kStressSlackSeconds either side) reaches kStressedAccent and at least kStressedShare of the
// strongest accent within kStressWindowSeconds of the word: the phrase leans on it, as on a
// contrast ("not them, *us*"), not on the content words around it.
constexpr double kStressSlackSeconds = 0.05;
constexpr double kStressWindowSeconds = 1.0;
constexpr double kStressedAccent = 0.35;
constexpr double kStressedShare = 0.8;

bool pronoun_kind(text::SemanticKind kind) {
  return kind == text::SemanticKind::self || kind == text::SemanticKind::you;
}

bool stressed(const TimedSemanticTag& timed, const audio::Features& features) {
  double own = 0.0, near = 0.0;
  for (const audio::Accent& accent : features.accents) {
    if (accent.time >= timed.start - kStressSlackSeconds && accent.time <= timed.end + kStressSlackSeconds)
      own = std::max(own, static_cast<double>(accent.strength));
    if (accent.time >= timed.start - kStressWindowSeconds && accent.time <= timed.end + kStressWindowSeconds)
      near = std::max(near, static_cast<double>(accent.strength));
  }
  return own >= kStressedAccent && own >= kStressedShare * near;
}

}  // namespace

std::vector<float> speech_envelope(const audio::Features& features, double frame_rate,
                                   double duration) {
  if (!std::isfinite(frame_rate) || frame_rate <= 0.0)
    fail("speech envelope: frame rate {} is not positive", frame_rate);
  if (!std::isfinite(duration) || duration <= 0.0)
    fail("speech envelope: duration {} s is not positive", duration);
  const int frames = std::max(1, static_cast<int>(std::lround(duration * frame_rate)));
  std::vector<float> envelope(u(frames), 0.0f);
  if (features.frame_count == 0) return envelope;

  const double loudness_scale =
      percentile({features.rms.begin(), features.rms.end()}, 100.0 * kLoudnessPercentile);
  float loudest = 0.0f;
  for (float r : features.rms) loudest = std::max(loudest, r);
  const double gate = loudest * std::pow(10.0, -kSilenceDecibels / 20.0);
  for (int f = 0; f < frames; ++f) {
    const double t = f / frame_rate;
    double value = 0.0;
    if (loudness_scale > 0.0)
      value = std::min(kLoudnessCap, sample(features.rms, features, t) / loudness_scale);
    for (const auto& accent : features.accents) {
      const double d = (t - accent.time) / kAccentSigmaSeconds;
      if (std::abs(d) < 4.0) value += accent.strength * std::exp(-0.5 * d * d);
    }
    envelope[u(f)] = static_cast<float>(value);
  }
  envelope = moving_average<float>(envelope, static_cast<int>(std::lround(kSmoothingSeconds * frame_rate / 2)));
  for (int f = 0; f < frames; ++f)
    if (sample(features.rms, features, f / frame_rate) <= gate) envelope[u(f)] = 0.0f;
  return envelope;
}

std::vector<body::SemanticCue> semantic_cues(const Analysis& analysis,
                                             std::vector<std::size_t>* tags,
                                             std::vector<std::size_t>* unstressed) {
  std::vector<body::SemanticCue> cues;
  if (tags) tags->clear();
  if (unstressed) unstressed->clear();
  const double duration = analysis.speech.audio.duration();
  for (std::size_t i = 0; i < analysis.semantic.size(); ++i) {
    const auto& timed = analysis.semantic[i];
    if (!timed.timed) continue;
    if (pronoun_kind(timed.tag.kind) && !timed.tag.forced && !stressed(timed, analysis.features)) {
      if (unstressed) unstressed->push_back(i);
      continue;
    }
    body::SemanticCue cue;
    cue.kind = timed.tag.kind;
    cue.stroke_time = std::clamp(timed.stroke, 0.0, duration);
    cue.first_word = timed.tag.first_word;
    cue.word_count = timed.tag.word_count;
    cues.push_back(cue);
    if (tags) tags->push_back(i);
  }
  return cues;
}

BodyPerformance animate_body(const Analysis& analysis, const body::MotionDatabase& db,
                             const BodyOptions& options) {
  BodyPerformance out;
  const double duration = analysis.speech.audio.duration();
  if (duration <= 0.0) fail("body: the speech is empty");
  if (!body::lively(db))
    log::warn("body: the motion database is nearly still (its 90th-percentile node moves under "
              "{:g} leg lengths per second): the body will barely gesture; build it from takes "
              "with speech gestures in them",
              body::kLivelyNodeStrength);
  // Silence before the first word (a lead-in, or the speaker's own): the body rests there, and
  // retrieval starts at the first word, its first gesture prepared in the silence before it
  // (RetrievalOptions::max_lead_seconds). A continuation goes on at once.
  const bool continues = options.continuation || options.retrieval.start_node;
  const int skipped = continues || analysis.speech.words.empty()
                          ? 0
                          : static_cast<int>(std::floor(analysis.speech.words.front().start * db.frame_rate));
  const double offset = skipped / db.frame_rate;
  body::RetrievalInput input;
  input.duration_seconds = duration - offset;
  input.cues = semantic_cues(analysis, &out.cue_tags, &out.unstressed_tags);
  out.cues = input.cues;
  for (auto& cue : input.cues) cue.stroke_time = std::max(0.0, cue.stroke_time - offset);
  input.onset_envelope = speech_envelope(analysis.features, db.frame_rate, duration);
  input.onset_envelope.erase(input.onset_envelope.begin(),
                             input.onset_envelope.begin() +
                                 std::min<std::ptrdiff_t>(skipped, static_cast<std::ptrdiff_t>(input.onset_envelope.size())));
  for (double t : analysis.features.onsets)
    if (t >= offset && t <= duration) input.onsets.push_back(t - offset);
  out.plan = body::retrieve_motion(db, input, options.retrieval);
  // Back on the speech's clock: the first slot starts in the silence (its node's first frame held
  // before it).
  out.plan.duration_seconds = duration;
  for (auto& node : out.plan.nodes) {
    node.start_seconds += offset;
    node.end_seconds += offset;
    if (node.stroke_seconds) *node.stroke_seconds += offset;
  }
  for (auto& pause : out.plan.pauses) {
    pause.start_seconds += offset;
    pause.end_seconds += offset;
  }
  out.plan.loudness = speech_envelope(analysis.features, db.frame_rate, duration);
  body::SynthesisOptions synthesis = options.synthesis;
  if (synthesis.frame_rate == 0.0) synthesis.frame_rate = analysis.features.fps;
  out.clip = body::synthesize_motion(db, out.plan, synthesis,
                                     options.continuation ? &*options.continuation : nullptr);
  // One body frame per face frame: the features (and the face) have a frame at each end.
  if (options.synthesis.frame_rate == 0.0 && analysis.features.frame_count > 0)
    out.clip.frames.resize(u(analysis.features.frame_count), out.clip.frames.back());
  out.database_fps = db.frame_rate;
  out.bones = db.bones;
  for (const auto& planned : out.plan.nodes) {
    const auto& node = db.nodes.at(u(planned.node));
    out.sources.push_back({db.takes.at(u(node.take)).source, node.first_frame,
                           node.first_frame + planned.node_frames, node.kind,
                           body::planned_time(db, planned, node.stroke_frame)});
  }
  return out;
}

motion::BoneMap body_bones(const BodyPerformance& body) {
  return body.bones.mapped_count() > 0 ? body.bones
                                       : motion::map_bones(body.clip.skeleton, "the body motion");
}

nlohmann::ordered_json plan_json(const BodyPerformance& body, const Analysis& analysis) {
  nlohmann::ordered_json plan;
  plan["database_fps"] = body.database_fps;
  plan["total_cost"] = rounded(body.plan.total_cost);
  auto& nodes = plan["nodes"] = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < body.plan.nodes.size(); ++i) {
    const auto& planned = body.plan.nodes[i];
    const auto& source = body.sources.at(i);
    nlohmann::ordered_json j;
    j["node"] = planned.node;
    j["source"] = source.take;
    j["first_frame"] = source.first_frame;
    j["end_frame"] = source.end_frame;
    j["kind"] = source.kind ? std::string(text::to_string(*source.kind)) : std::string("beat");
    j["start"] = rounded(planned.start_seconds);
    j["end"] = rounded(planned.end_seconds);
    j["stroke"] = rounded(source.stroke);
    j["warp"] = rounded(planned.warp);
    j["transition_cost"] = rounded(planned.transition_cost);
    j["semantic_cost"] = rounded(planned.semantic_cost);
    j["rhythm_cost"] = rounded(planned.rhythm_cost);
    if (planned.cue) {
      const std::size_t tag = body.cue_tags.at(*planned.cue);
      j["semantic"] = tag;
      j["semantic_kind"] = std::string(text::to_string(analysis.semantic.at(tag).tag.kind));
      j["word"] = analysis.semantic.at(tag).word;
    }
    nodes.push_back(std::move(j));
  }
  auto& fallback = plan["beat_fallback"] = nlohmann::ordered_json::array();
  for (std::size_t cue : body.plan.fallback_cues) fallback.push_back(body.cue_tags.at(cue));
  auto& unstressed = plan["unstressed_pronouns"] = nlohmann::ordered_json::array();
  for (std::size_t tag : body.unstressed_tags) unstressed.push_back(tag);
  auto& pauses = plan["pauses"] = nlohmann::ordered_json::array();
  for (const auto& pause : body.plan.pauses)
    pauses.push_back({{"start", rounded(pause.start_seconds)}, {"end", rounded(pause.end_seconds)}});
  return plan;
}

}  // namespace orate::pipeline
