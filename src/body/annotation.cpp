#include "orate/body/annotation.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

#include "orate/core/error.hpp"
#include "orate/core/file.hpp"

namespace orate::body {
namespace {

using nlohmann::json;

constexpr std::size_t kMaxAnnotationBytes = std::size_t{64} << 20;

json parse_json(std::string_view text, std::string_view source) {
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::parse_error& error) {
    fail("{}: not valid JSON ({})", source, error.what());
  }
}

std::optional<double> optional_seconds(const json& segment, const char* field, std::string_view where) {
  const auto it = segment.find(field);
  if (it == segment.end() || it->is_null()) return std::nullopt;
  if (!it->is_number()) fail("{}: field '{}' must be a number of seconds", where, field);
  const double value = it->get<double>();
  if (!std::isfinite(value) || value < 0.0)
    fail("{}: field '{}' is {}, expected a time of at least 0 s", where, field, value);
  return value;
}

TakeAnnotation annotation_from(const json& object, std::string_view source) {
  if (!object.is_object()) fail("{}: an annotation must be a JSON object", source);
  TakeAnnotation out;
  if (const auto style = object.find("style"); style != object.end()) {
    if (!style->is_array()) fail("{}: field 'style' must be an array of strings", source);
    for (const json& tag : *style) {
      if (!tag.is_string()) fail("{}: field 'style' must be an array of strings", source);
      out.style.push_back(tag.get<std::string>());
    }
  }
  if (const auto segments = object.find("segments"); segments != object.end()) {
    if (!segments->is_array()) fail("{}: field 'segments' must be an array", source);
    for (std::size_t i = 0; i < segments->size(); ++i) {
      const json& item = (*segments)[i];
      const std::string where = fmt::format("{}: segment {}", source, i);
      if (!item.is_object()) fail("{} must be an object", where);
      const auto kind_field = item.find("kind");
      if (kind_field == item.end() || !kind_field->is_string())
        fail("{}: missing string field 'kind'", where);
      const std::string name = kind_field->get<std::string>();
      const auto kind = text::semantic_kind_named(name);
      if (!kind)
        fail("{}: unknown kind '{}' (expected one of the 24 semantic kinds: one two three four "
             "five left right up down forward backward self you here big small yes no greeting "
             "farewell thanks question emphasis stop)",
             where, name);
      SemanticSegment segment;
      segment.kind = *kind;
      segment.start = optional_seconds(item, "start", where);
      segment.end = optional_seconds(item, "end", where);
      segment.stroke = optional_seconds(item, "stroke", where);
      if (segment.start && segment.end && *segment.end <= *segment.start)
        fail("{}: end {:.3f} s is not after start {:.3f} s", where, *segment.end, *segment.start);
      out.segments.push_back(segment);
    }
  }
  return out;
}

void check_format(const json& document, std::string_view expected, std::string_view source) {
  const auto version = document.find("version");
  if (version == document.end() || !version->is_number_integer())
    fail("{}: missing integer field 'version' (this orate reads version {})", source,
         kAnnotationVersion);
  if (version->get<int>() != kAnnotationVersion)
    fail("{}: {} version {}, this orate reads version {}", source, expected, version->get<int>(),
         kAnnotationVersion);
}

}  // namespace

TakeAnnotation parse_annotation_json(std::string_view json_text, std::string_view source) {
  return annotation_from(parse_json(json_text, source), source);
}

std::optional<TakeAnnotation> read_sidecar(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  const std::string source = path.string();
  const json document = parse_json(read_text_file(path, kMaxAnnotationBytes), source);
  if (!document.is_object()) return std::nullopt;
  const auto format = document.find("format");
  if (format == document.end()) return std::nullopt;  // someone else's JSON (dataset labels)
  if (!format->is_string() || format->get<std::string>() != kAnnotationFormat)
    fail("{}: field 'format' is {}, expected \"{}\"", source, format->dump(), kAnnotationFormat);
  check_format(document, kAnnotationFormat, source);
  return annotation_from(document, source);
}

AnnotationManifest read_annotation_manifest(const std::filesystem::path& path) {
  const std::string source = path.string();
  const json document = parse_json(read_text_file(path, kMaxAnnotationBytes), source);
  if (!document.is_object() || !document.contains("format") || !document["format"].is_string() ||
      document["format"].get<std::string>() != kManifestFormat)
    fail("{}: not an annotation manifest (expected \"format\": \"{}\")", source, kManifestFormat);
  check_format(document, kManifestFormat, source);
  const auto takes = document.find("takes");
  if (takes == document.end() || !takes->is_object())
    fail("{}: missing object field 'takes' (file name without extension -> annotation)", source);
  AnnotationManifest out;
  out.source = path;
  for (const auto& [name, value] : takes->items())
    out.takes.emplace(name, annotation_from(value, fmt::format("{}: take '{}'", source, name)));
  return out;
}

std::vector<ResolvedSegment> resolve_segments(const TakeAnnotation& annotation,
                                              double take_seconds, double frame_rate,
                                              std::string_view source) {
  const double slack = 1.0 / frame_rate;
  std::vector<ResolvedSegment> out;
  for (std::size_t i = 0; i < annotation.segments.size(); ++i) {
    const SemanticSegment& segment = annotation.segments[i];
    ResolvedSegment r{segment.kind, segment.start.value_or(0.0),
                      segment.end.value_or(take_seconds), segment.stroke};
    const auto kind = text::to_string(segment.kind);
    if (r.start >= take_seconds)
      fail("{}: segment {} ({}) starts at {:.3f} s, at or after the take's end ({:.3f} s)", source,
           i, kind, r.start, take_seconds);
    if (r.end > take_seconds + slack)
      fail("{}: segment {} ({}) ends at {:.3f} s, after the take's end ({:.3f} s)", source, i,
           kind, r.end, take_seconds);
    r.end = std::min(r.end, take_seconds);
    if (r.end <= r.start)
      fail("{}: segment {} ({}) is empty ({:.3f} s to {:.3f} s)", source, i, kind, r.start, r.end);
    if (r.stroke && (*r.stroke < r.start || *r.stroke > r.end))
      fail("{}: segment {} ({}) has its stroke at {:.3f} s, outside {:.3f} s to {:.3f} s", source,
           i, kind, *r.stroke, r.start, r.end);
    out.push_back(r);
  }
  std::sort(out.begin(), out.end(),
            [](const ResolvedSegment& a, const ResolvedSegment& b) { return a.start < b.start; });
  for (std::size_t i = 1; i < out.size(); ++i)
    if (out[i].start < out[i - 1].end - 1e-9)
      fail("{}: segments overlap ({} ends at {:.3f} s, {} starts at {:.3f} s)", source,
           text::to_string(out[i - 1].kind), out[i - 1].end, text::to_string(out[i].kind),
           out[i].start);
  return out;
}

}  // namespace orate::body
