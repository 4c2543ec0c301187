#include "orate/face/livelink_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <optional>
#include <vector>

#include "orate/core/error.hpp"
#include "orate/core/file.hpp"

namespace orate::face {

namespace {

constexpr Seconds kDay = 24.0 * 3600.0;
// Largest CSV read (bytes): about 12 hours of 60 fps capture.
constexpr std::size_t kMaxCsvBytes = std::size_t{1} << 30;
// Timecode rates tried when LiveLinkOptions::timecode_fps is 0.
constexpr std::array<int, 7> kStandardTimecodeRates = {24, 25, 30, 48, 50, 60, 120};
// A measured row rate within this fraction of a whole number is taken to be that number.
constexpr double kFpsSnapTolerance = 0.005;
// Frame rate assumed for a file of one row when none is given.
constexpr double kSingleRowFps = 30.0;

struct Timecode {
  int hours = 0, minutes = 0, seconds = 0, frame = 0;
  double subframe = 0.0;  // [0, 1)

  Seconds time(int timecode_fps) const {
    return hours * 3600.0 + minutes * 60.0 + seconds + (frame + subframe) / timecode_fps;
  }
};

std::optional<int> parse_digits(std::string_view text, std::size_t max_digits) {
  if (text.empty() || text.size() > max_digits) return std::nullopt;
  int value = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    value = value * 10 + (c - '0');
  }
  return value;
}

// Structure only; the frame is checked against the timecode rate by the caller.
std::optional<Timecode> parse_timecode_fields(std::string_view text) {
  std::array<std::string_view, 4> parts;
  std::size_t begin = 0;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    auto colon = text.find(':', begin);
    if ((colon == std::string_view::npos) != (i == parts.size() - 1)) return std::nullopt;
    parts[i] = text.substr(begin, colon == std::string_view::npos ? text.npos : colon - begin);
    begin = colon + 1;
  }
  std::string_view frame_text = parts[3], fraction_text;
  if (auto dot = frame_text.find('.'); dot != std::string_view::npos) {
    fraction_text = frame_text.substr(dot + 1);
    frame_text = frame_text.substr(0, dot);
    if (fraction_text.empty()) return std::nullopt;
  }
  auto hours = parse_digits(parts[0], 2), minutes = parse_digits(parts[1], 2),
       seconds = parse_digits(parts[2], 2), frame = parse_digits(frame_text, 3);
  if (!hours || !minutes || !seconds || !frame) return std::nullopt;
  if (*hours > 23 || *minutes > 59 || *seconds > 59) return std::nullopt;
  Timecode tc{*hours, *minutes, *seconds, *frame, 0.0};
  double scale = 0.1;
  for (char c : fraction_text) {
    if (c < '0' || c > '9') return std::nullopt;
    tc.subframe += (c - '0') * scale;
    scale /= 10.0;
  }
  return tc;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t begin = 0;
  while (true) {
    auto comma = line.find(',', begin);
    fields.push_back(trim(line.substr(begin, comma == line.npos ? line.npos : comma - begin)));
    if (comma == line.npos) break;
    begin = comma + 1;
  }
  return fields;
}

std::optional<double> parse_number(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc{} || end != text.data() + text.size()) return std::nullopt;
  return value;
}

// Where each value column of the header goes.
struct Column {
  bool is_rotation = false;
  int channel = 0;
  std::string name;  // as written in the header
};

struct Row {
  std::size_t line = 0;
  Timecode timecode;
  std::vector<float> weights;    // kBlendShapeCount
  std::vector<float> rotations;  // kRotationCount or empty
};

std::vector<Column> parse_header(const std::vector<std::string_view>& fields,
                                 std::string_view source, bool& has_rotations) {
  const std::string at_line_1 = fmt::format("{}: line 1: ", source);
  if (fields.size() < 2 || fields[0].empty())
    fail("{}: line 1: not a Live Link Face CSV header (expected Timecode,BlendShapeCount,...)",
         source);
  auto lower_equal = [](std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
             return (x | 0x20) == (y | 0x20);
           });
  };
  if (!lower_equal(fields[0], "Timecode"))
    fail("{}first column is '{}', expected Timecode", at_line_1, fields[0]);
  if (!lower_equal(fields[1], "BlendShapeCount"))
    fail("{}second column is '{}', expected BlendShapeCount", at_line_1, fields[1]);

  std::vector<Column> columns;
  std::array<bool, kBlendShapeCount> seen_shape{};
  std::array<bool, kRotationCount> seen_rotation{};
  for (std::size_t i = 2; i < fields.size(); ++i) {
    Column column;
    column.name = std::string(fields[i]);
    if (auto shape = find_blend_shape(fields[i])) {
      if (seen_shape[static_cast<std::size_t>(*shape)])
        fail("{}column {} appears twice", at_line_1, livelink_name(*shape));
      seen_shape[static_cast<std::size_t>(*shape)] = true;
      column.channel = index(*shape);
    } else if (auto rotation = find_rotation(fields[i])) {
      if (seen_rotation[static_cast<std::size_t>(*rotation)])
        fail("{}column {} appears twice", at_line_1, livelink_name(*rotation));
      seen_rotation[static_cast<std::size_t>(*rotation)] = true;
      column.is_rotation = true;
      column.channel = index(*rotation);
    } else {
      fail("{}unknown column '{}' (column {})", at_line_1, fields[i], i + 1);
    }
    columns.push_back(std::move(column));
  }
  std::vector<std::string> missing;
  for (BlendShape shape : all_blend_shapes())
    if (!seen_shape[static_cast<std::size_t>(shape)]) missing.push_back(livelink_name(shape));
  if (!missing.empty())
    fail("{}missing column{} {}", at_line_1, missing.size() > 1 ? "s" : "",
         fmt::join(missing, ", "));
  auto rotation_count = std::count(seen_rotation.begin(), seen_rotation.end(), true);
  if (rotation_count != 0 && rotation_count != kRotationCount) {
    for (Rotation rotation : all_rotations())
      if (!seen_rotation[static_cast<std::size_t>(rotation)]) missing.push_back(livelink_name(rotation));
    fail("{}missing column{} {} (the rotations come all nine or none)", at_line_1,
         missing.size() > 1 ? "s" : "", fmt::join(missing, ", "));
  }
  has_rotations = rotation_count == kRotationCount;
  return columns;
}

Row parse_row(const std::vector<std::string_view>& fields, std::size_t line,
              const std::vector<Column>& columns, bool has_rotations, std::string_view source) {
  auto expected = columns.size() + 2;
  if (fields.size() != expected)
    fail("{}: line {}: {} fields, but the header has {} columns ({})", source, line,
         fields.size(), expected, fields.size() > expected ? "extra values" : "missing values");
  Row row;
  row.line = line;
  auto timecode = parse_timecode_fields(fields[0]);
  if (!timecode)
    fail("{}: line {}: bad timecode '{}' (expected HH:MM:SS:FF.mmm)", source, line, fields[0]);
  row.timecode = *timecode;
  auto count = parse_number(fields[1]);
  if (!count || *count != std::floor(*count))
    fail("{}: line {}: BlendShapeCount '{}' is not a whole number", source, line, fields[1]);
  if (*count < 0 || static_cast<std::size_t>(*count) != columns.size())
    fail("{}: line {}: BlendShapeCount is {}, but the header has {} value columns", source, line,
         fields[1], columns.size());
  row.weights.assign(kBlendShapeCount, 0.0f);
  if (has_rotations) row.rotations.assign(kRotationCount, 0.0f);
  for (std::size_t i = 0; i < columns.size(); ++i) {
    auto text = fields[i + 2];
    auto value = parse_number(text);
    if (!value)
      fail("{}: line {}, column {}: '{}' is not a number", source, line, columns[i].name, text);
    if (!std::isfinite(*value))
      fail("{}: line {}, column {}: '{}' is not a finite number", source, line, columns[i].name,
           text);
    auto channel = static_cast<std::size_t>(columns[i].channel);
    if (columns[i].is_rotation)
      row.rotations[channel] = static_cast<float>(*value);
    else
      row.weights[channel] = static_cast<float>(std::clamp(*value, 0.0, 1.0));
  }
  return row;
}

int infer_timecode_rate(const std::vector<Row>& rows, std::string_view source) {
  int largest = 0;
  std::size_t line = 0;
  for (const auto& row : rows)
    if (row.timecode.frame > largest) largest = row.timecode.frame, line = row.line;
  for (int rate : kStandardTimecodeRates)
    if (largest < rate) return rate;
  fail("{}: line {}: timecode frame {} is above every standard timecode rate (up to {})", source,
       line, largest, kStandardTimecodeRates.back());
}

double measure_fps(const std::vector<Seconds>& times) {
  if (times.size() < 2) return kSingleRowFps;
  std::vector<double> intervals;
  intervals.reserve(times.size() - 1);
  for (std::size_t i = 1; i < times.size(); ++i) intervals.push_back(times[i] - times[i - 1]);
  auto middle = intervals.begin() + static_cast<long>(intervals.size() / 2);
  std::nth_element(intervals.begin(), middle, intervals.end());
  double fps = 1.0 / *middle;
  double whole = std::round(fps);
  if (whole > 0 && std::abs(fps - whole) <= kFpsSnapTolerance * whole) fps = whole;
  return std::min(fps, 1000.0);
}

}  // namespace

std::string format_timecode(Seconds time, int timecode_fps) {
  if (timecode_fps <= 0 || timecode_fps > 1000)
    fail("timecode rate {} is outside [1, 1000]", timecode_fps);
  if (!std::isfinite(time) || time < 0.0) fail("timecode of a negative time {} s", time);
  time = std::fmod(time, kDay);
  // Thousandths of a timecode frame, counted as one integer so rounding carries correctly.
  auto ticks = static_cast<long long>(std::llround(time * timecode_fps * 1000.0));
  ticks %= static_cast<long long>(kDay) * timecode_fps * 1000;
  auto subframe = ticks % 1000;
  auto frames = ticks / 1000;
  auto frame = frames % timecode_fps;
  auto seconds = frames / timecode_fps;
  return fmt::format("{:02}:{:02}:{:02}:{:02}.{:03}", seconds / 3600, seconds / 60 % 60,
                     seconds % 60, frame, subframe);
}

Seconds parse_timecode(std::string_view text, int timecode_fps) {
  if (timecode_fps <= 0 || timecode_fps > 1000)
    fail("timecode rate {} is outside [1, 1000]", timecode_fps);
  auto timecode = parse_timecode_fields(text);
  if (!timecode) fail("bad timecode '{}' (expected HH:MM:SS:FF.mmm)", text);
  if (timecode->frame >= timecode_fps)
    fail("bad timecode '{}': frame {} is not below the timecode rate {}", text, timecode->frame,
         timecode_fps);
  return timecode->time(timecode_fps);
}

FaceTrack parse_livelink_csv(std::string_view text, std::string_view source,
                             const LiveLinkOptions& options) {
  if (options.timecode_fps < 0 || options.timecode_fps > 1000)
    fail("{}: timecode rate {} is outside [0, 1000]", source, options.timecode_fps);
  if (options.fps != 0.0 && !(options.fps > 0.0 && options.fps <= 1000.0))
    fail("{}: fps {} is outside (0, 1000]", source, options.fps);
  if (!(options.max_gap_seconds > 0.0 && options.max_gap_seconds <= 3600.0))
    fail("{}: max_gap_seconds {} is outside (0, 3600]", source, options.max_gap_seconds);

  // Lines, keeping their numbers; blank lines (a trailing newline, an editor's extra line) are
  // skipped.
  std::vector<std::pair<std::size_t, std::string_view>> lines;
  std::size_t begin = 0, number = 0;
  while (begin < text.size()) {
    auto end = text.find('\n', begin);
    auto line = text.substr(begin, end == text.npos ? text.npos : end - begin);
    ++number;
    if (!trim(line).empty()) lines.emplace_back(number, line);
    if (end == text.npos) break;
    begin = end + 1;
  }
  if (lines.empty()) fail("{}: empty file", source);
  if (lines.front().first != 1)
    fail("{}: line 1: empty; the header must be the first line", source);

  bool has_rotations = false;
  auto columns = parse_header(split_fields(lines.front().second), source, has_rotations);
  if (lines.size() == 1) fail("{}: no frames after the header", source);

  std::vector<Row> rows;
  rows.reserve(lines.size() - 1);
  for (std::size_t i = 1; i < lines.size(); ++i)
    rows.push_back(
        parse_row(split_fields(lines[i].second), lines[i].first, columns, has_rotations, source));

  int timecode_fps =
      options.timecode_fps > 0 ? options.timecode_fps : infer_timecode_rate(rows, source);
  std::vector<Seconds> times;
  times.reserve(rows.size());
  Seconds day_offset = 0.0;
  for (const auto& row : rows) {
    if (row.timecode.frame >= timecode_fps)
      fail("{}: line {}: bad timecode: frame {} is not below the timecode rate {}", source,
           row.line, row.timecode.frame, timecode_fps);
    Seconds t = row.timecode.time(timecode_fps) + day_offset;
    // A capture running through midnight: the clock restarts at 00:00:00.
    if (!times.empty() && t < times.back() && times.back() - t > kDay / 2) {
      day_offset += kDay;
      t += kDay;
    }
    if (!times.empty() && t <= times.back())
      fail("{}: line {}: timecode {} is not after the previous row's", source, row.line,
           format_timecode(std::fmod(t, kDay), timecode_fps));
    if (!times.empty() && t - times.back() > options.max_gap_seconds)
      fail("{}: line {}: timecode jumps {:.3f} s after the previous row (more than {} s)", source,
           row.line, t - times.back(), options.max_gap_seconds);
    times.push_back(t);
  }

  double fps = options.fps > 0.0 ? options.fps : measure_fps(times);
  Seconds first = times.front();
  auto frame_count = static_cast<int>(std::floor((times.back() - first) * fps + 0.5)) + 1;
  auto track = FaceTrack::neutral(fps, frame_count, has_rotations, first);

  // Each grid frame takes the nearest row within half a frame (the captured values unchanged);
  // frames in a gap are interpolated between the rows on either side.
  std::size_t next = 0;  // first row after the grid time
  for (int f = 0; f < frame_count; ++f) {
    Seconds t = first + f / fps;
    while (next < times.size() && times[next] <= t) ++next;
    std::size_t before = next == 0 ? 0 : next - 1;
    std::size_t after = std::min(next, times.size() - 1);
    auto out = track.frame(f);
    auto copy_rotations = [&](auto&& value_of) {
      if (!has_rotations) return;
      for (int k = 0; k < kRotationCount; ++k)
        track.rotations[static_cast<std::size_t>(f) * kRotationCount + static_cast<std::size_t>(k)] =
            value_of(k);
    };
    double half = 0.5 / fps;
    std::optional<std::size_t> nearest;
    if (std::abs(t - times[before]) <= half) nearest = before;
    if (std::abs(times[after] - t) <= half &&
        (!nearest || std::abs(times[after] - t) < std::abs(t - times[before])))
      nearest = after;
    if (nearest) {
      const auto& row = rows[*nearest];
      std::copy(row.weights.begin(), row.weights.end(), out.begin());
      copy_rotations([&](int k) { return row.rotations[static_cast<std::size_t>(k)]; });
    } else {
      const auto& a = rows[before];
      const auto& b = rows[after];
      auto u = static_cast<float>((t - times[before]) / (times[after] - times[before]));
      for (int k = 0; k < kBlendShapeCount; ++k) {
        auto i = static_cast<std::size_t>(k);
        out[i] = a.weights[i] + (b.weights[i] - a.weights[i]) * u;
      }
      copy_rotations([&](int k) {
        auto i = static_cast<std::size_t>(k);
        return a.rotations[i] + (b.rotations[i] - a.rotations[i]) * u;
      });
    }
  }
  return track;
}

FaceTrack read_livelink_csv(const std::filesystem::path& file, const LiveLinkOptions& options) {
  auto text = read_text_file(file, kMaxCsvBytes);
  return parse_livelink_csv(text, file.string(), options);
}

std::string format_livelink_csv(const FaceTrack& track, const LiveLinkOptions& options) {
  check_face_track(track);
  if (options.timecode_fps <= 0 || options.timecode_fps > 1000)
    fail("Live Link CSV: timecode rate {} is outside [1, 1000]", options.timecode_fps);
  if (track.start_time < 0.0)
    fail("Live Link CSV: the track starts at {} s; timecodes cannot be negative",
         track.start_time);
  bool rotations = options.write_rotations;
  fmt::memory_buffer out;
  out.reserve(static_cast<std::size_t>(track.frame_count + 1) * 64 * 14);
  fmt::format_to(std::back_inserter(out), "Timecode,BlendShapeCount");
  for (BlendShape shape : all_blend_shapes())
    fmt::format_to(std::back_inserter(out), ",{}", livelink_name(shape));
  if (rotations)
    for (Rotation rotation : all_rotations())
      fmt::format_to(std::back_inserter(out), ",{}", livelink_name(rotation));
  out.push_back('\n');
  int count = kBlendShapeCount + (rotations ? kRotationCount : 0);
  for (int f = 0; f < track.frame_count; ++f) {
    fmt::format_to(std::back_inserter(out), "{},{}",
                   format_timecode(track.frame_time(f), options.timecode_fps), count);
    for (float w : track.frame(f)) fmt::format_to(std::back_inserter(out), ",{:.10f}", w);
    if (rotations)
      for (Rotation rotation : all_rotations())
        fmt::format_to(std::back_inserter(out), ",{:.10f}",
                       track.has_rotations() ? track.at(f, rotation) : 0.0f);
    out.push_back('\n');
  }
  return fmt::to_string(out);
}

void write_livelink_csv(const std::filesystem::path& file, const FaceTrack& track,
                        const LiveLinkOptions& options) {
  std::string text;
  try {
    text = format_livelink_csv(track, options);
  } catch (const Error& error) {
    fail("{}: {}", file.string(), error.what());
  }
  write_text_file(file, text);
}

}  // namespace orate::face
