#include <cmath>

#include "orate/pipeline/analyze.hpp"
#include "orate/speech/phonemes.hpp"

namespace orate::pipeline {

namespace {

// Times to the microsecond, features to 6 significant digits: exact enough, and keeps the JSON
// readable and diffable.
double round_time(double t) { return std::round(t * 1e6) / 1e6; }
double round_level(double x) { return std::round(x * 1000) / 1000; }

nlohmann::ordered_json floats(const std::vector<float>& values) {
  auto out = nlohmann::ordered_json::array();
  for (float v : values) {
    double x = v;
    if (x != 0.0 && std::isfinite(x)) {
      double scale = std::pow(10.0, std::floor(std::log10(std::abs(x))) - 5);
      x = std::round(x / scale) * scale;
    }
    out.push_back(x);
  }
  return out;
}

nlohmann::ordered_json stats_json(const audio::NormalizationStats& stats) {
  return {{"mean", floats(stats.mean)}, {"stddev", floats(stats.stddev)}};
}

}  // namespace

nlohmann::ordered_json to_json(const Analysis& analysis, const JsonOptions& options) {
  const auto& track = analysis.speech;
  nlohmann::ordered_json out;
  out["version"] = 1;
  out["duration"] = round_time(track.audio.duration());
  out["language"] = track.language;
  out["text"] = analysis.text;
  out["source"] = std::string(to_string(analysis.source));
  out["confidence"] = std::round(analysis.confidence * 1000) / 1000;
  auto& phonemes = out["phonemes"] = nlohmann::ordered_json::array();
  for (const auto& p : track.phonemes) {
    nlohmann::ordered_json item{{"symbol", p.value.symbol},
                        {"start", round_time(p.start)},
                        {"end", round_time(p.end)},
                        {"viseme", std::string(speech::to_string(speech::viseme_of(p.value.symbol)))}};
    if (p.value.stress >= 0) item["stress"] = p.value.stress;
    if (p.value.word >= 0) item["word"] = p.value.word;
    phonemes.push_back(std::move(item));
  }
  auto& words = out["words"] = nlohmann::ordered_json::array();
  for (const auto& w : track.words) {
    words.push_back({{"text", w.value.text},
                     {"start", round_time(w.start)},
                     {"end", round_time(w.end)},
                     {"text_begin", w.value.text_begin},
                     {"text_end", w.value.text_end}});
  }
  auto span = [](const TimedPhrase& p) {
    nlohmann::ordered_json item{{"text", p.text},
                                {"start", round_time(p.start)},
                                {"end", round_time(p.end)},
                                {"text_begin", p.text_begin},
                                {"text_end", p.text_end}};
    if (p.intention) {
      item["intention"] = std::string(text::to_string(*p.intention));
      item["intensity"] = round_level(p.intensity);
    }
    return item;
  };
  auto& phrases = out["phrases"] = nlohmann::ordered_json::array();
  for (const auto& p : analysis.phrases) {
    auto item = span(p);
    item["sentence"] = p.sentence;
    phrases.push_back(std::move(item));
  }
  auto& semantic = out["semantic"] = nlohmann::ordered_json::array();
  for (const auto& s : analysis.semantic) {
    nlohmann::ordered_json item{{"kind", std::string(text::to_string(s.tag.kind))},
                                {"word", s.word},
                                {"start", round_time(s.start)},
                                {"end", round_time(s.end)},
                                {"stroke", round_time(s.stroke)},
                                {"text", s.tag.text},
                                {"text_begin", s.tag.begin},
                                {"text_end", s.tag.end}};
    if (s.tag.kind == text::SemanticKind::clip) item["clip"] = s.tag.clip;
    if (s.tag.forced) item["forced"] = true;
    if (!s.timed) item["timed"] = false;
    semantic.push_back(std::move(item));
  }
  auto& intentions = out["intentions"] = nlohmann::ordered_json::array();
  for (const auto& i : analysis.intentions) {
    nlohmann::ordered_json item{{"tag", std::string(text::to_string(i.intention.tag))},
                                {"intensity", round_level(i.intention.intensity)},
                                {"start", round_time(i.start)},
                                {"end", round_time(i.end)},
                                {"text", i.text},
                                {"text_begin", i.intention.begin},
                                {"text_end", i.intention.end},
                                {"sentence", i.intention.sentence}};
    if (i.intention.forced) item["forced"] = true;
    if (!i.timed) item["timed"] = false;
    intentions.push_back(std::move(item));
  }
  auto& sentences = out["sentences"] = nlohmann::ordered_json::array();
  for (const auto& s : analysis.sentences) sentences.push_back(span(s));
  auto& pauses = out["pauses"] = nlohmann::ordered_json::array();
  for (const auto& p : analysis.pauses) {
    nlohmann::ordered_json item{{"seconds", round_time(p.seconds)}, {"text_offset", p.text_offset}};
    if (p.timed) {
      item["start"] = round_time(p.start);
      item["end"] = round_time(p.end);
    }
    pauses.push_back(std::move(item));
  }

  const auto& f = analysis.features;
  nlohmann::ordered_json features{{"fps", f.fps},
                          {"frame_count", f.frame_count},
                          {"start_time", round_time(f.start_time)}};
  auto& onsets = features["onsets"] = nlohmann::ordered_json::array();
  for (auto t : f.onsets) onsets.push_back(round_time(t));
  auto& accents = features["accents"] = nlohmann::ordered_json::array();
  for (const auto& a : f.accents)
    accents.push_back({{"time", round_time(a.time)}, {"strength", std::round(a.strength * 1e4) / 1e4}});
  if (options.frame_features) {
    features["rms"] = floats(f.rms);
    features["f0"] = floats(f.f0);
    features["voicing"] = floats(f.voicing);
    features["onset_strength"] = floats(f.onset_strength);
  }
  if (options.spectral_features) {
    features["n_mels"] = f.n_mels;
    features["n_mfcc"] = f.n_mfcc;
    features["log_mel"] = floats(f.log_mel);
    features["mfcc"] = floats(f.mfcc);
    features["log_mel_stats"] = stats_json(f.log_mel_stats);
    features["mfcc_stats"] = stats_json(f.mfcc_stats);
  }
  out["features"] = std::move(features);
  return out;
}

}  // namespace orate::pipeline
