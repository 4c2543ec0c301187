#include "orate/face/expression.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "face_random.hpp"
#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/text/tags.hpp"

namespace orate::face {

namespace detail {
// The text of assets/expressions.json, compiled in from a source file CMake generates.
std::string_view embedded_expressions_json();
}  // namespace detail

namespace {

using nlohmann::json;

constexpr std::string_view kFormat = "orate-expressions";
constexpr int kVersion = 1;
constexpr std::size_t kMaxLibraryBytes = 16u << 20;
constexpr std::uint64_t kSalt = 0x45585052u;  // "EXPR"
// A question's raise shows on its last this-many seconds (the final rise).
constexpr double kQuestionSeconds = 0.8;

double number_field(const json& entry, const char* key, const std::string& where) {
  auto it = entry.find(key);
  if (it == entry.end()) fail("{}: missing \"{}\"", where, key);
  if (!it->is_number()) fail("{}: \"{}\" must be a number of seconds", where, key);
  double value = it->get<double>();
  if (!std::isfinite(value)) fail("{}: \"{}\" is not finite", where, key);
  return value;
}

Expression parse_expression(const json& entry, const std::string& where) {
  if (!entry.is_object()) fail("{}: must be an object", where);
  Expression e;
  auto name = entry.find("name");
  if (name == entry.end() || !name->is_string() || name->get<std::string>().empty())
    fail("{}: missing \"name\"", where);
  e.name = name->get<std::string>();
  const std::string at = fmt::format("{} '{}'", where, e.name);
  for (const auto& [key, value] : entry.items())
    if (key != "name" && key != "group" && key != "onset" && key != "hold" && key != "offset" &&
        key != "channels" && key != "note")
      fail("{}: unknown field \"{}\" (fields: name group onset hold offset channels note)", at,
           key);
  auto group = entry.find("group");
  if (group == entry.end() || !group->is_string()) fail("{}: missing \"group\"", at);
  e.group = group->get<std::string>();
  e.onset = number_field(entry, "onset", at);
  e.hold = number_field(entry, "hold", at);
  e.offset = number_field(entry, "offset", at);
  if (e.onset <= 0.0 || e.onset > 5.0) fail("{}: \"onset\" {} s must be in (0, 5]", at, e.onset);
  if (e.hold < 0.0 || e.hold > 10.0) fail("{}: \"hold\" {} s must be in [0, 10]", at, e.hold);
  if (e.offset <= 0.0 || e.offset > 5.0)
    fail("{}: \"offset\" {} s must be in (0, 5]", at, e.offset);
  auto channels = entry.find("channels");
  if (channels == entry.end() || !channels->is_object() || channels->empty())
    fail("{}: \"channels\" must be an object of ARKit channel weights", at);
  for (const auto& [channel, weight] : channels->items()) {
    auto shape = find_blend_shape(channel);
    if (!shape)
      fail("{}: unknown channel '{}' (ARKit-52 names such as mouthSmileLeft)", at, channel);
    for (const auto& [seen, w] : e.channels)
      if (seen == *shape) fail("{}: channel '{}' given twice", at, channel);
    if (!weight.is_number()) fail("{}: channel '{}' must have a number", at, channel);
    double value = weight.get<double>();
    if (!(value > 0.0 && value <= 1.0))
      fail("{}: channel '{}' weight {} must be in (0, 1]", at, channel, value);
    e.channels.emplace_back(*shape, static_cast<float>(value));
  }
  return e;
}

}  // namespace

const ExpressionGroup* ExpressionLibrary::find_group(std::string_view group_name) const {
  for (const auto& g : groups)
    if (g.name == group_name) return &g;
  return nullptr;
}

const Expression* ExpressionLibrary::find(std::string_view expression_name) const {
  for (const auto& e : expressions)
    if (e.name == expression_name) return &e;
  return nullptr;
}

ExpressionLibrary parse_expression_library(std::string_view text, const std::string& source) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    fail("{}: not valid JSON: {}", source, e.what());
  }
  if (!root.is_object()) fail("{}: must be a JSON object", source);
  if (root.value("format", std::string()) != kFormat)
    fail("{}: \"format\" must be \"{}\"", source, kFormat);
  if (!root.contains("version") || !root["version"].is_number_integer() ||
      root["version"].get<int>() != kVersion)
    fail("{}: unsupported \"version\" {} (this build reads version {})", source,
         root.contains("version") ? root["version"].dump() : "(missing)", kVersion);

  ExpressionLibrary library;
  library.source = source;
  auto groups = root.find("groups");
  if (groups == root.end() || !groups->is_object())
    fail(
        "{}: \"groups\" must be an object of group names to \"intention\" or "
        "\"conversational\"",
        source);
  for (const auto& [group_name, kind] : groups->items()) {
    const std::string where = fmt::format("{}: groups.{}", source, group_name);
    if (!kind.is_string() || (kind != "intention" && kind != "conversational"))
      fail("{}: must be \"intention\" or \"conversational\"", where);
    bool intention = kind == "intention";
    if (intention != text::intention_tag_named(group_name).has_value())
      fail("{}: {}", where,
           intention ? "is not an intention tag (happiness sadness anger fear surprise disgust "
                       "emphasis)"
                     : "is an intention tag: declare it \"intention\"");
    library.groups.push_back({group_name, intention, {}});
  }

  auto expressions = root.find("expressions");
  if (expressions == root.end() || !expressions->is_array())
    fail("{}: \"expressions\" must be an array", source);
  for (std::size_t i = 0; i < expressions->size(); ++i) {
    auto e = parse_expression((*expressions)[i], fmt::format("{}: expressions[{}]", source, i));
    const std::string at = fmt::format("{}: expressions[{}] '{}'", source, i, e.name);
    if (library.find(e.name)) fail("{}: name used twice", at);
    auto group = std::find_if(library.groups.begin(), library.groups.end(),
                              [&](const auto& g) { return g.name == e.group; });
    if (group == library.groups.end())
      fail("{}: group '{}' is not declared in \"groups\"", at, e.group);
    group->expressions.push_back(library.expressions.size());
    library.expressions.push_back(std::move(e));
  }
  for (std::size_t t = 0; t < text::kIntentionTagCount; ++t) {
    auto tag = text::to_string(static_cast<text::IntentionTag>(t));
    const auto* group = library.find_group(tag);
    if (!group) fail("{}: missing group '{}' (every intention tag needs expressions)", source, tag);
    if (group->expressions.empty()) fail("{}: group '{}' has no expressions", source, tag);
  }
  return library;
}

ExpressionLibrary load_expression_library(const std::filesystem::path& path) {
  return parse_expression_library(read_text_file(path, kMaxLibraryBytes), path.string());
}

const ExpressionLibrary& default_expression_library() {
  static const ExpressionLibrary library = parse_expression_library(
      detail::embedded_expressions_json(), "assets/expressions.json (built in)");
  return library;
}

double PlacedExpression::envelope(Seconds t) const {
  if (t <= start || t >= end) return 0.0;
  if (t < apex) return detail::smoothstep((t - start) / (apex - start));
  if (t <= release) return 1.0;
  return 1.0 - detail::smoothstep((t - release) / (end - release));
}

std::vector<PlacedExpression> place_expressions(const ExpressionLibrary& library,
                                                const FaceCues& cues,
                                                const ExpressionOptions& options) {
  if (!(options.intensity_variation >= 0.0 && options.intensity_variation <= 0.5))
    fail("expression intensity_variation {} must be in [0, 0.5]", options.intensity_variation);
  if (!(options.lead_seconds >= 0.0 && options.lead_seconds <= 1.0))
    fail("expression lead_seconds {} must be in [0, 1]", options.lead_seconds);
  if (!(options.apex_share > 0.0 && options.apex_share < 1.0))
    fail("expression apex_share {} must be in (0, 1)", options.apex_share);
  if (!(options.conversational_intensity >= 0.0 && options.conversational_intensity <= 1.0))
    fail("expression conversational_intensity {} must be in [0, 1]",
         options.conversational_intensity);
  if (!(options.thinking_pause_seconds >= 0.1 && options.thinking_pause_seconds <= 10.0))
    fail("expression thinking_pause_seconds {} must be in [0.1, 10]",
         options.thinking_pause_seconds);

  std::vector<ExpressionCue> all = cues.intentions;
  if (options.conversational) {
    auto add = [&](const char* group, Seconds start, Seconds end) {
      if (library.find_group(group))
        all.push_back({group, options.conversational_intensity, start, end, false, true});
    };
    for (const auto& phrase : cues.phrases)
      if (phrase.question)
        add("question", std::max(phrase.start, phrase.end - kQuestionSeconds), phrase.end);
    for (Seconds t : cues.yes) add("agreement", t - 0.1, t + 0.5);
    for (const auto& pause : cues.pauses)
      if (pause.end - pause.start >= options.thinking_pause_seconds)
        add("thinking", pause.start + 0.1, pause.end);
    std::stable_sort(all.begin(), all.end(),
                     [](const auto& a, const auto& b) { return a.start < b.start; });
  }

  detail::Random random(options.seed, kSalt);
  std::map<std::string, std::size_t, std::less<>> last_used;
  std::vector<PlacedExpression> placed;
  for (const auto& cue : all) {
    const auto* group = library.find_group(cue.group);
    if (!group || group->expressions.empty())
      fail("{}: no expressions for '{}'", library.source, cue.group);
    // Variety: never the group's previous expression again.
    std::vector<std::size_t> candidates = group->expressions;
    if (auto last = last_used.find(cue.group); last != last_used.end() && candidates.size() > 1)
      std::erase(candidates, last->second);
    const std::size_t chosen = candidates[random.index(candidates.size())];
    last_used[cue.group] = chosen;
    const auto& e = library.expressions[chosen];

    PlacedExpression p;
    p.expression = chosen;
    p.name = e.name;
    p.group = e.group;
    p.cue_start = cue.start;
    p.cue_end = cue.end;
    p.forced = cue.forced;
    p.conversational = cue.conversational;
    double variation = random.uniform(-1.0, 1.0) * options.intensity_variation;
    p.intensity =
        std::clamp(cue.forced ? cue.intensity : cue.intensity * (1.0 + variation), 0.0, 1.0);
    const double span = std::max(0.0, cue.end - cue.start);
    p.apex = std::clamp(cue.start - options.lead_seconds + e.onset, cue.start,
                        cue.start + options.apex_share * span);
    p.start = p.apex - e.onset;
    p.release = std::max(cue.end, p.apex + e.hold);
    p.end = p.release + e.offset;
    placed.push_back(p);
  }
  // Within each stream (intentions, conversational cues), an expression yields to the next one:
  // its offset starts when the next onset does, so the two cross-fade instead of stacking.
  for (bool conversational : {false, true}) {
    PlacedExpression* previous = nullptr;
    for (auto& p : placed) {
      if (p.conversational != conversational) continue;
      if (previous && p.start < previous->release) {
        previous->release = std::max(previous->apex, p.start);
        previous->end = previous->release + library.expressions[previous->expression].offset;
      }
      previous = &p;
    }
  }
  return placed;
}

FaceTrack render_expressions(const ExpressionLibrary& library,
                             const std::vector<PlacedExpression>& placed, const FaceTrack& grid) {
  FaceTrack layer = FaceTrack::neutral(grid.fps, grid.frame_count, false, grid.start_time);
  for (const auto& p : placed) {
    const auto& e = library.expressions.at(p.expression);
    int first = std::max(0, static_cast<int>(std::floor((p.start - grid.start_time) * grid.fps)));
    int last = std::min(grid.frame_count - 1,
                        static_cast<int>(std::ceil((p.end - grid.start_time) * grid.fps)));
    for (int f = first; f <= last; ++f) {
      double share = p.intensity * p.envelope(grid.frame_time(f));
      if (share <= 0.0) continue;
      for (const auto& [shape, weight] : e.channels)
        layer.set(f, shape,
                  std::min(1.0f, layer.at(f, shape) + static_cast<float>(share * weight)));
    }
  }
  return layer;
}

}  // namespace orate::face
