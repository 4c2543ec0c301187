// `orate eval body`: the body metrics on a clip, its speech and optionally its plan.
#include "orate/pipeline/body_eval.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "orate/core/error.hpp"
#include "orate/motion/bone_map.hpp"
#include "orate/text/tags.hpp"

namespace orate::pipeline {
namespace {

double number(const nlohmann::json& object, const char* key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number() || !std::isfinite(it->get<double>()))
    fail("{} has no numeric \"{}\"", where, key);
  return it->get<double>();
}

std::string string_field(const nlohmann::json& object, const char* key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_string())
    fail("{} has no string \"{}\"", where, key);
  return it->get<std::string>();
}

double rounded(double x, double scale = 1e3) { return std::round(x * scale) / scale; }

}  // namespace

body::SpeechRhythm speech_rhythm(const audio::Features& features, double duration) {
  body::SpeechRhythm speech;
  speech.duration = duration;
  for (double t : features.onsets)
    if (t >= 0.0 && t <= duration) speech.onsets.push_back(t);
  speech.envelope = features.rms;
  speech.envelope_rate = features.fps;
  return speech;
}

BodyPlanSummary read_body_plan(const nlohmann::json& performance, const std::string& source) {
  if (!performance.is_object() || !performance.contains("body") ||
      !performance["body"].is_object())
    fail("{}: not a performance with body motion (no \"body\" object; made with orate animate "
         "--motion-db?)", source);
  const auto& plan = performance["body"]["plan"];
  if (!plan.is_object() || !plan.contains("nodes") || !plan["nodes"].is_array())
    fail("{}: body.plan has no \"nodes\" array", source);
  BodyPlanSummary summary;
  const auto& nodes = plan["nodes"];
  std::string previous_take;
  double previous_end = -1.0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const std::string where = fmt::format("{}: body.plan.nodes[{}]", source, i);
    const auto& node = nodes[i];
    if (!node.is_object()) fail("{} is not an object", where);
    const double start = number(node, "start", where);
    const std::string take = string_field(node, "source", where);
    const double first_frame = number(node, "first_frame", where);
    // A node that continues its take where the previous one stopped is no join.
    if (i > 0 && (take != previous_take || first_frame != previous_end)) summary.joins.push_back(start);
    previous_take = take;
    previous_end = number(node, "end_frame", where);
    const std::string kind = string_field(node, "kind", where);
    summary.node_kinds.push_back(kind);
    if (kind == "beat") continue;
    const auto semantic = text::semantic_kind_named(kind);
    if (!semantic) fail("{} has unknown kind '{}'", where, kind);
    summary.gestures.push_back({*semantic, number(node, "stroke", where)});
  }
  // Where the motion calmed in a pause resumes: a transition too (body::join_times).
  if (plan.contains("pauses")) {
    if (!plan["pauses"].is_array()) fail("{}: body.plan.pauses is not an array", source);
    const double end = nodes.empty() ? 0.0 : number(nodes.back(), "end", source + ": body.plan.nodes.back()");
    for (std::size_t i = 0; i < plan["pauses"].size(); ++i) {
      const std::string where = fmt::format("{}: body.plan.pauses[{}]", source, i);
      const auto& pause = plan["pauses"][i];
      if (!pause.is_object()) fail("{} is not an object", where);
      const double pause_end = number(pause, "end", where);
      if (number(pause, "start", where) > pause_end) fail("{} ends before it starts", where);
      if (pause_end < end) summary.joins.push_back(pause_end);
    }
    std::sort(summary.joins.begin(), summary.joins.end());
    summary.joins.erase(std::unique(summary.joins.begin(), summary.joins.end()), summary.joins.end());
  }
  // The tags a plan's field lists (indices into "semantic").
  const auto listed = [&](const char* field) {
    std::vector<bool> out;
    if (plan.contains(field) && plan[field].is_array())
      for (const auto& index : plan[field]) {
        if (!index.is_number_unsigned()) fail("{}: body.plan.{} holds a non-index", source, field);
        const auto i = index.get<std::size_t>();
        if (out.size() <= i) out.resize(i + 1, false);
        out[i] = true;
      }
    return out;
  };
  const std::vector<bool> fallback = listed("beat_fallback");
  const std::vector<bool> unstressed = listed("unstressed_pronouns");
  if (performance.contains("semantic") && performance["semantic"].is_array()) {
    const auto& semantic = performance["semantic"];
    for (std::size_t i = 0; i < semantic.size(); ++i) {
      if (i < fallback.size() && fallback[i]) {
        ++summary.fallback_tags;
        continue;
      }
      if (i < unstressed.size() && unstressed[i]) {
        ++summary.unstressed_tags;
        continue;
      }
      const std::string where = fmt::format("{}: semantic[{}]", source, i);
      const auto& tag = semantic[i];
      if (!tag.is_object()) fail("{} is not an object", where);
      if (tag.contains("timed") && tag["timed"] == false) continue;
      const std::string kind = string_field(tag, "kind", where);
      const auto parsed = text::semantic_kind_named(kind);
      if (!parsed) fail("{} has unknown kind '{}'", where, kind);
      body::SemanticCue cue;
      cue.kind = *parsed;
      cue.stroke_time = number(tag, "stroke", where);
      summary.tags.push_back(cue);
    }
  }
  return summary;
}

BodyEvalReport evaluate_body(const BodyEvalInput& input) {
  const motion::BoneMap bones =
      input.bone_map.empty()
          ? motion::map_bones(input.motion.skeleton, input.motion_source)
          : motion::map_bones(input.motion.skeleton, input.bone_map, input.motion_source,
                              input.bone_map_source);
  BodyEvalReport report;
  report.frames = input.motion.frame_count();
  report.fps = input.motion.frame_rate;
  report.duration = input.motion.duration();
  report.frozen_seconds = input.options.frozen_seconds;
  report.rhythm = body::rhythm_alignment(input.motion, bones, input.speech, input.options);
  report.skating = body::foot_skating(input.motion, bones, input.options);
  report.still = body::still_while_speaking(input.motion, bones, input.speech, input.options);
  report.turning = body::angular_motion(input.motion, bones, input.options);
  report.rest = body::rest_at_ends(input.motion, bones, input.options);
  if (input.plan) {
    std::map<std::string, int> counts;
    for (const auto& kind : input.plan->node_kinds) ++counts[kind];
    for (const auto& [kind, count] : counts)
      report.kinds.push_back(
          {kind, count, static_cast<double>(count) / static_cast<double>(input.plan->node_kinds.size())});
    std::stable_sort(report.kinds.begin(), report.kinds.end(),
                     [](const KindShare& a, const KindShare& b) { return a.nodes > b.nodes; });
    report.roughness = body::transition_roughness(input.motion, bones, input.plan->joins, input.options);
    report.coverage = body::semantic_coverage(input.plan->tags, input.plan->gestures, input.options);
    report.readability = body::gesture_readability(input.motion, bones, input.plan->gestures);
    report.fallback_tags = input.plan->fallback_tags;
    report.unstressed_tags = input.plan->unstressed_tags;
  }
  if (input.other) report.diversity = body::diversity(input.motion, *input.other, bones, input.options);
  return report;
}

std::string format_report(const BodyEvalReport& r) {
  std::string out = fmt::format("motion: {} frames at {:g} fps ({:.2f} s)\n", r.frames, r.fps, r.duration);
  const auto beats = [](const char* name, const body::BeatAlignment& b) {
    return fmt::format("{}: {} beats, alignment {:.3f} (over onsets {:.3f}), shifted {:.3f} +- {:.3f}, "
                       "z {:.2f}\n", name, b.beat_times.size(), b.score, b.score_over_onsets,
                       b.shifted_mean, b.shifted_std, b.z_score);
  };
  out += fmt::format("speech: {} onsets\n", r.rhythm.speech_onsets);
  out += beats("strokes (strength maxima)", r.rhythm.maxima);
  out += beats("holds (strength minima)", r.rhythm.minima);
  out += fmt::format("envelope correlation: {:.3f} at lag 0, {:.3f} at {:+.3f} s (+: motion follows)\n",
                     r.rhythm.envelope_correlation_at_zero, r.rhythm.envelope_correlation,
                     r.rhythm.best_lag_seconds);
  out += fmt::format("foot skating: {:.2f} cm/s mean, {:.2f} cm/s p95, feet in contact {:.1f}%\n",
                     r.skating.mean_speed_cm_per_s, r.skating.p95_speed_cm_per_s,
                     100.0 * r.skating.contact_fraction);
  out += fmt::format("hands still while speaking: {:.0f}% of {:.1f} s, longest {:.2f} s at {:.2f} s, "
                     "{} stretches over {:g} s\n", 100.0 * r.still.still_fraction,
                     r.still.speaking_seconds, r.still.longest_seconds, r.still.longest_start,
                     r.still.frozen_stretches, r.frozen_seconds);
  for (const auto& g : r.turning.groups)
    out += fmt::format("turning, {}: max {:.1f} deg/frame ({} at {:.2f} s), p99.9 {:.1f}; "
                       "acceleration max {:.1f} deg/frame^2 ({} at {:.2f} s), p99.9 {:.1f} (30 fps frames)\n",
                       g.group, g.max_speed, g.max_speed_joint, g.max_speed_time, g.p999_speed,
                       g.max_acceleration, g.max_acceleration_joint, g.max_acceleration_time,
                       g.p999_acceleration);
  const auto rest = [](bool at_rest, double still, double height) {
    return fmt::format("{} (hands still {:.2f} s, higher wrist at {:.2f} of hips to neck)",
                       at_rest ? "at rest" : "not at rest", still, height);
  };
  out += fmt::format("start: {}\n", rest(r.rest.starts_at_rest, r.rest.start_still_seconds,
                                          r.rest.start_hand_height));
  out += fmt::format("end: {}\n", rest(r.rest.ends_at_rest, r.rest.end_still_seconds,
                                        r.rest.end_hand_height));
  if (!r.kinds.empty()) {
    out += "kinds:";
    for (std::size_t i = 0; i < r.kinds.size(); ++i)
      out += fmt::format("{} {} {:.0f}% ({})", i ? "," : "", r.kinds[i].kind,
                         100.0 * r.kinds[i].share, r.kinds[i].nodes);
    out += "\n";
  }
  if (r.roughness)
    out += fmt::format("transition roughness: {:.2f} (peak join jerk / in-clip p99; mean per join "
                       "{:.2f}, {} joins)\n", r.roughness->roughness, r.roughness->mean_join_ratio,
                       r.roughness->joins);
  if (r.coverage)
    out += fmt::format("semantic coverage: {:.2f} ({} of {} tags; {} more of kinds the database "
                       "lacks, {} unstressed pronouns left to the rhythm)\n", r.coverage->fraction,
                       r.coverage->covered, r.coverage->tags, r.fallback_tags, r.unstressed_tags);
  if (!r.readability.empty()) {
    int gestures = 0, read = 0;
    std::string kinds, failures;
    for (const body::KindReadability& k : r.readability) {
      gestures += k.gestures;
      read += k.read;
      kinds += fmt::format("{} {} {}/{}", kinds.empty() ? "" : ",", text::to_string(k.kind), k.read,
                           k.gestures);
      for (const std::string& failure : k.failures) failures += fmt::format("  {}\n", failure);
    }
    out += fmt::format("readable from the front: {} of {} semantic gestures ({})\n{}", read,
                       gestures, kinds.substr(1), failures);
  }
  if (r.diversity)
    out += fmt::format("diversity: {:.2f} cm ({:.3f} leg lengths) mean joint distance\n",
                       r.diversity->mean_distance_cm, r.diversity->mean_distance_leg_lengths);
  return out;
}

nlohmann::ordered_json to_json(const BodyEvalReport& r) {
  nlohmann::ordered_json j;
  j["duration"] = rounded(r.duration, 1e6);
  j["frames"] = r.frames;
  j["fps"] = r.fps;
  const auto beats = [](const body::BeatAlignment& b) {
    nlohmann::ordered_json o;
    o["beats"] = b.beat_times.size();
    o["alignment"] = rounded(b.score);
    o["alignment_over_onsets"] = rounded(b.score_over_onsets);
    o["shifted_mean"] = rounded(b.shifted_mean);
    o["shifted_std"] = rounded(b.shifted_std);
    o["z_score"] = rounded(b.z_score);
    return o;
  };
  auto& rhythm = j["rhythm"];
  rhythm["speech_onsets"] = r.rhythm.speech_onsets;
  rhythm["maxima"] = beats(r.rhythm.maxima);
  rhythm["minima"] = beats(r.rhythm.minima);
  rhythm["envelope_correlation_at_zero"] = rounded(r.rhythm.envelope_correlation_at_zero);
  rhythm["envelope_correlation"] = rounded(r.rhythm.envelope_correlation);
  rhythm["best_lag_seconds"] = rounded(r.rhythm.best_lag_seconds);
  auto& skating = j["foot_skating"];
  skating["mean_cm_per_s"] = rounded(r.skating.mean_speed_cm_per_s);
  skating["p95_cm_per_s"] = rounded(r.skating.p95_speed_cm_per_s);
  skating["contact_fraction"] = rounded(r.skating.contact_fraction);
  auto& still = j["still_while_speaking"];
  still["speaking_seconds"] = rounded(r.still.speaking_seconds);
  still["still_fraction"] = rounded(r.still.still_fraction);
  still["longest_seconds"] = rounded(r.still.longest_seconds);
  still["longest_start"] = rounded(r.still.longest_start);
  still["frozen_stretches"] = r.still.frozen_stretches;
  still["frozen_seconds"] = r.frozen_seconds;
  auto& turning = j["turning"];
  turning["unit"] = "degrees per frame at 30 fps (acceleration: per frame, per frame)";
  turning["max_speed"] = rounded(r.turning.max_speed);
  turning["max_acceleration"] = rounded(r.turning.max_acceleration);
  for (const auto& g : r.turning.groups) {
    auto& o = turning["groups"][g.group];
    o["max_speed"] = rounded(g.max_speed);
    o["max_speed_joint"] = g.max_speed_joint;
    o["max_speed_time"] = rounded(g.max_speed_time);
    o["p999_speed"] = rounded(g.p999_speed);
    o["max_acceleration"] = rounded(g.max_acceleration);
    o["max_acceleration_joint"] = g.max_acceleration_joint;
    o["max_acceleration_time"] = rounded(g.max_acceleration_time);
    o["p999_acceleration"] = rounded(g.p999_acceleration);
  }
  auto& rest = j["rest"];
  rest["starts_at_rest"] = r.rest.starts_at_rest;
  rest["start_still_seconds"] = rounded(r.rest.start_still_seconds);
  rest["start_hand_height"] = rounded(r.rest.start_hand_height);
  rest["ends_at_rest"] = r.rest.ends_at_rest;
  rest["end_still_seconds"] = rounded(r.rest.end_still_seconds);
  rest["end_hand_height"] = rounded(r.rest.end_hand_height);
  if (!r.kinds.empty()) {
    auto& kinds = j["kinds"] = nlohmann::ordered_json::array();
    for (const auto& k : r.kinds)
      kinds.push_back({{"kind", k.kind}, {"nodes", k.nodes}, {"share", rounded(k.share)}});
  }
  if (r.roughness) {
    j["roughness"]["value"] = rounded(r.roughness->roughness);
    j["roughness"]["mean_join_ratio"] = rounded(r.roughness->mean_join_ratio);
    j["roughness"]["joins"] = r.roughness->joins;
  }
  if (r.coverage) {
    j["semantic_coverage"]["fraction"] = rounded(r.coverage->fraction);
    j["semantic_coverage"]["covered"] = r.coverage->covered;
    j["semantic_coverage"]["tags"] = r.coverage->tags;
    j["semantic_coverage"]["tags_without_gesture_kind"] = r.fallback_tags;
    j["semantic_coverage"]["unstressed_pronouns"] = r.unstressed_tags;
  }
  if (!r.readability.empty()) {
    auto& readable = j["readability"];
    int gestures = 0, read = 0;
    for (const body::KindReadability& k : r.readability) {
      gestures += k.gestures;
      read += k.read;
      auto& o = readable["kinds"][std::string(text::to_string(k.kind))];
      o["gestures"] = k.gestures;
      o["read"] = k.read;
      o["failures"] = k.failures;
    }
    readable["gestures"] = gestures;
    readable["read"] = read;
  }
  if (r.diversity) {
    j["diversity"]["mean_distance_cm"] = rounded(r.diversity->mean_distance_cm);
    j["diversity"]["mean_distance_leg_lengths"] = rounded(r.diversity->mean_distance_leg_lengths, 1e4);
  }
  return j;
}

}  // namespace orate::pipeline
