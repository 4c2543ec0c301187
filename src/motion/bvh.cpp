#include "orate/motion/bvh.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cctype>
#include <cmath>
#include <numbers>

#include "orate/core/strings.hpp"
#include "orate/core/error.hpp"
#include "orate/core/file.hpp"
#include "orate/core/log.hpp"

namespace orate::motion {

namespace {

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}


bool istarts_with(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && iequals_ascii(s.substr(0, prefix.size()), prefix);
}

// Parses a whole token as a double (accepts a leading '+', which from_chars does not).
std::optional<double> parse_number(std::string_view token) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  double value = 0.0;
  const char* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

struct Token {
  std::string_view text;
  int line = 0;
};

// Whitespace-separated tokens with their line numbers; names are read as the rest of a line.
class Lexer {
 public:
  Lexer(std::string_view text, std::string_view source) : text_(text), source_(source) {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
  }

  template <typename... Args>
  [[noreturn]] void error(int line, fmt::format_string<Args...> format, Args&&... args) const {
    fail("{}:{}: {}", source_, line, fmt::format(format, std::forward<Args>(args)...));
  }

  // Next token, or an empty one (with the last line number) at the end of the text.
  Token next() {
    skip_space();
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return {text_.substr(start, pos_ - start), line_};
  }

  Token peek() {
    const std::size_t saved_pos = pos_;
    const int saved_line = line_;
    Token token = next();
    pos_ = saved_pos;
    line_ = saved_line;
    return token;
  }

  // The rest of the current line, trimmed; moves past it (not past the newline).
  Token rest_of_line() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    return {trim(text_.substr(start, pos_ - start)), line_};
  }

  Token expect(std::string_view keyword, std::string_view where) {
    Token token = next();
    if (token.text.empty()) error(token.line, "file ends where '{}' {} was expected", keyword, where);
    if (!iequals_ascii(token.text, keyword))
      error(token.line, "expected '{}' {}, found '{}'", keyword, where, token.text);
    return token;
  }

  double number(std::string_view what) {
    Token token = next();
    if (token.text.empty()) error(token.line, "file ends where {} was expected", what);
    auto value = parse_number(token.text);
    if (!value) error(token.line, "{} is '{}', not a number", what, token.text);
    if (!std::isfinite(*value)) error(token.line, "{} is '{}', not a finite number", what, token.text);
    return *value;
  }

  Vec3 vector(std::string_view what) {
    Vec3 v;
    for (int i = 0; i < 3; ++i) v[i] = number(what);
    return v;
  }

  int line() const { return line_; }
  std::size_t position() const { return pos_; }
  std::string_view text() const { return text_; }
  std::string_view source() const { return source_; }

 private:
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }

  std::string_view text_;
  std::string_view source_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

// How one joint's values are laid out in a frame line.
struct ChannelLayout {
  int first_value = 0;  // index of the joint's first channel in the frame
  std::vector<Channel> channels;
};

class HierarchyParser {
 public:
  HierarchyParser(Lexer& lexer, double length_scale) : lexer_(lexer), scale_(length_scale) {}

  Skeleton parse() {
    lexer_.expect("HIERARCHY", "at the start of a BVH file");
    for (;;) {
      Token token = lexer_.peek();
      if (token.text.empty()) lexer_.error(token.line, "file ends before the MOTION block");
      if (iequals_ascii(token.text, "MOTION")) break;
      lexer_.next();
      if (!iequals_ascii(token.text, "ROOT"))
        lexer_.error(token.line, "expected ROOT or MOTION, found '{}'", token.text);
      parse_joint(-1, token.line, "ROOT");
    }
    if (skeleton_.empty()) lexer_.error(lexer_.line(), "HIERARCHY has no ROOT joint");
    return std::move(skeleton_);
  }

 private:
  // After "ROOT"/"JOINT": name, "{", OFFSET, CHANNELS, then children, End Site, "}".
  void parse_joint(int parent, int keyword_line, std::string_view keyword) {
    Token name = lexer_.rest_of_line();
    std::string_view joint_name = name.text;
    bool brace_on_name_line = false;
    if (!joint_name.empty() && joint_name.back() == '{') {
      joint_name = trim(joint_name.substr(0, joint_name.size() - 1));
      brace_on_name_line = true;
    }
    if (joint_name.empty()) lexer_.error(keyword_line, "{} without a joint name", keyword);
    if (!brace_on_name_line) lexer_.expect("{", fmt::format("after {} {}", keyword, joint_name));

    Joint joint;
    joint.name = std::string(joint_name);
    joint.parent = parent;
    std::optional<Vec3> offset;
    std::optional<std::vector<Channel>> channels;
    int index = -1;
    const int opening_line = keyword_line;

    auto add_to_skeleton = [&](int line) {
      if (index >= 0) return;
      if (!offset) lexer_.error(line, "joint '{}' has no OFFSET before its children", joint.name);
      if (!channels) lexer_.error(line, "joint '{}' has no CHANNELS line", joint.name);
      if (skeleton_.find(joint.name))
        lexer_.error(opening_line, "joint name '{}' is used twice", joint.name);
      joint.offset = *offset;
      joint.channels = *channels;
      index = skeleton_.add_joint(joint);
    };

    for (;;) {
      Token token = lexer_.next();
      if (token.text.empty())
        lexer_.error(token.line, "file ends inside joint '{}' (missing '}}')", joint.name);
      if (iequals_ascii(token.text, "OFFSET")) {
        if (index >= 0) lexer_.error(token.line, "OFFSET of '{}' after its children", joint.name);
        if (offset) lexer_.error(token.line, "joint '{}' has two OFFSETs", joint.name);
        offset = lexer_.vector(fmt::format("OFFSET of '{}'", joint.name)) * scale_;
      } else if (iequals_ascii(token.text, "CHANNELS")) {
        if (index >= 0) lexer_.error(token.line, "CHANNELS of '{}' after its children", joint.name);
        if (channels) lexer_.error(token.line, "joint '{}' has two CHANNELS lines", joint.name);
        channels = parse_channels(joint.name);
      } else if (iequals_ascii(token.text, "JOINT")) {
        add_to_skeleton(token.line);
        parse_joint(index, token.line, "JOINT");
      } else if (iequals_ascii(token.text, "End")) {
        add_to_skeleton(token.line);
        lexer_.expect("Site", "after 'End'");
        lexer_.expect("{", fmt::format("after End Site of '{}'", joint.name));
        lexer_.expect("OFFSET", fmt::format("in End Site of '{}'", joint.name));
        const Vec3 end = lexer_.vector(fmt::format("End Site OFFSET of '{}'", joint.name)) * scale_;
        lexer_.expect("}", fmt::format("closing End Site of '{}'", joint.name));
        if (skeleton_.joint(index).end_site)
          lexer_.error(token.line, "joint '{}' has two End Sites", joint.name);
        skeleton_.set_end_site(index, end);
      } else if (token.text == "}") {
        add_to_skeleton(token.line);
        return;
      } else if (iequals_ascii(token.text, "MOTION") || iequals_ascii(token.text, "ROOT")) {
        lexer_.error(token.line, "'{}' inside joint '{}' (missing '}}')", token.text, joint.name);
      } else {
        lexer_.error(token.line, "unexpected '{}' in joint '{}'", token.text, joint.name);
      }
    }
  }

  std::vector<Channel> parse_channels(const std::string& joint_name) {
    Token count_token = lexer_.next();
    int count = -1;
    auto [ptr, ec] = std::from_chars(count_token.text.data(),
                                     count_token.text.data() + count_token.text.size(), count);
    if (ec != std::errc() || ptr != count_token.text.data() + count_token.text.size() ||
        count < 0 || count > 6)
      lexer_.error(count_token.line, "CHANNELS of '{}' must be a count from 0 to 6, found '{}'",
                   joint_name, count_token.text);
    std::vector<Channel> channels;
    for (int i = 0; i < count; ++i) {
      Token token = lexer_.next();
      auto channel = parse_channel_name(token.text);
      if (!channel)
        lexer_.error(token.line,
                     "'{}' is not a channel name (joint '{}' declares {} channels, {} found)",
                     token.text, joint_name, count, i);
      if (std::find(channels.begin(), channels.end(), *channel) != channels.end())
        lexer_.error(token.line, "joint '{}' lists channel {} twice", joint_name,
                     channel_name(*channel));
      channels.push_back(*channel);
    }
    return channels;
  }

  Lexer& lexer_;
  double scale_;
  Skeleton skeleton_;
};

// Converts one frame's channel values to a pose.
class FrameDecoder {
 public:
  FrameDecoder(const Skeleton& skeleton, double length_scale) : skeleton_(skeleton), scale_(length_scale) {}

  void decode(const double* values, Pose& pose) const {
    const int n = skeleton_.size();
    pose.rotations.resize(static_cast<std::size_t>(n));
    pose.translations.resize(static_cast<std::size_t>(n));
    const double* value = values;
    for (int j = 0; j < n; ++j) {
      const Joint& joint = skeleton_.joint(j);
      Vec3 translation = joint.offset;
      Quat rotation = Quat::Identity();
      for (Channel channel : joint.channels) {
        const double v = *value++;
        const int axis = static_cast<int>(channel_axis(channel));
        if (is_rotation(channel)) {
          rotation = rotation * Quat(Eigen::AngleAxisd(v * (std::numbers::pi / 180.0), Vec3::Unit(axis)));
        } else {
          translation[axis] = v * scale_;
        }
      }
      pose.rotations[static_cast<std::size_t>(j)] = rotation.normalized();
      pose.translations[static_cast<std::size_t>(j)] = translation;
    }
  }

 private:
  const Skeleton& skeleton_;
  double scale_;
};

void parse_motion(Lexer& lexer, const Skeleton& skeleton, double length_scale, Clip& clip) {
  lexer.expect("MOTION", "after the HIERARCHY");
  // "Frames: N" (also "Frames:N" or "Frames : N").
  Token frames_token = lexer.next();
  if (!istarts_with(frames_token.text, "Frames"))
    lexer.error(frames_token.line, "expected 'Frames:' after MOTION, found '{}'",
                frames_token.text.empty() ? "end of file" : frames_token.text);
  std::string_view count_text = frames_token.text.substr(6);
  if (count_text.empty()) count_text = lexer.next().text;
  if (!count_text.empty() && count_text.front() == ':') count_text.remove_prefix(1);
  if (count_text.empty()) count_text = lexer.next().text;
  long long frame_count = -1;
  auto [ptr, ec] = std::from_chars(count_text.data(), count_text.data() + count_text.size(),
                                   frame_count);
  if (ec != std::errc() || ptr != count_text.data() + count_text.size())
    lexer.error(frames_token.line, "'Frames:' must be followed by a whole number, found '{}'",
                count_text);
  if (frame_count <= 0)
    lexer.error(frames_token.line, "'Frames: {}': the clip has no frames", frame_count);

  Token frame_word = lexer.next();
  if (!iequals_ascii(frame_word.text, "Frame"))
    lexer.error(frame_word.line, "expected 'Frame Time:' after Frames, found '{}'",
                frame_word.text.empty() ? "end of file" : frame_word.text);
  Token time_word = lexer.next();
  std::string_view time_text;
  if (iequals_ascii(time_word.text, "Time:")) {
    time_text = lexer.next().text;
  } else if (istarts_with(time_word.text, "Time:")) {
    time_text = time_word.text.substr(5);
  } else {
    lexer.error(time_word.line, "expected 'Frame Time:', found 'Frame {}'", time_word.text);
  }
  auto frame_time = parse_number(time_text);
  if (!frame_time || !std::isfinite(*frame_time) || *frame_time <= 0.0)
    lexer.error(time_word.line, "Frame Time must be a positive number of seconds, found '{}'",
                time_text);
  clip.frame_rate = 1.0 / *frame_time;
  // Files round the frame time ("0.0333333"): take the whole frame rate it stands for.
  const double whole_rate = std::round(clip.frame_rate);
  if (whole_rate >= 1.0 && std::abs(clip.frame_rate - whole_rate) < 1e-4 * whole_rate)
    clip.frame_rate = whole_rate;

  // Frame lines start on the line after "Frame Time:".
  const std::string_view text = lexer.text();
  std::size_t pos = lexer.position();
  int line = lexer.line();
  {
    const std::size_t eol = text.find('\n', pos);
    pos = eol == std::string_view::npos ? text.size() : eol + 1;
    ++line;
  }
  const int values_per_frame = skeleton.channel_count();
  std::vector<double> values(static_cast<std::size_t>(values_per_frame));
  FrameDecoder decoder(skeleton, length_scale);
  clip.frames.reserve(static_cast<std::size_t>(frame_count));
  int last_line = line;
  while (pos < text.size() && clip.frame_count() < frame_count) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    const std::string_view content = trim(text.substr(pos, eol - pos));
    const int this_line = line;
    pos = eol + 1;
    ++line;
    if (content.empty()) continue;
    last_line = this_line;
    int count = 0;
    std::size_t i = 0;
    while (i < content.size()) {
      while (i < content.size() && is_space(content[i])) ++i;
      if (i >= content.size()) break;
      std::size_t start = i;
      while (i < content.size() && !is_space(content[i])) ++i;
      const std::string_view token = content.substr(start, i - start);
      if (count < values_per_frame) {
        auto value = parse_number(token);
        if (!value || !std::isfinite(*value)) {
          int joint_index = 0;
          int first = 0;
          while (first + static_cast<int>(skeleton.joint(joint_index).channels.size()) <= count) {
            first += static_cast<int>(skeleton.joint(joint_index).channels.size());
            ++joint_index;
          }
          const Joint& joint = skeleton.joint(joint_index);
          lexer.error(this_line, "frame {}: value {} ('{}', {} of joint '{}') is not a {}number",
                      clip.frame_count(), count + 1, token,
                      channel_name(joint.channels[static_cast<std::size_t>(count - first)]),
                      joint.name, value ? "finite " : "");
        }
        values[static_cast<std::size_t>(count)] = *value;
      }
      ++count;
    }
    if (count != values_per_frame)
      lexer.error(this_line, "frame {} has {} values, but the HIERARCHY declares {} channels",
                  clip.frame_count(), count, values_per_frame);
    Pose pose;
    decoder.decode(values.data(), pose);
    clip.frames.push_back(std::move(pose));
  }
  if (clip.frame_count() < frame_count)
    lexer.error(last_line, "MOTION block ends after {} of the {} frames that 'Frames:' declares",
                clip.frame_count(), frame_count);
  // Anything after the declared frames: tolerated (some exporters append frames or blank lines).
  const std::string_view rest = trim(text.substr(std::min(pos, text.size())));
  if (!rest.empty())
    log::warn("{}:{}: data after the {} declared frames is ignored", lexer.source(), line,
              frame_count);
}

// ---------------------------------------------------------------------------------------------
// Writing

class Writer {
 public:
  Writer(const Clip& clip, const BvhWriteOptions& options) : clip_(clip), options_(options) {}

  std::string write() {
    const Skeleton& skeleton = clip_.skeleton;
    if (skeleton.empty()) fail("BVH writer: the skeleton has no joints");
    if (clip_.frames.empty()) fail("BVH writer: the clip has no frames");
    if (!(clip_.frame_rate > 0.0) || !std::isfinite(clip_.frame_rate))
      fail("BVH writer: frame rate {} is not a positive number", clip_.frame_rate);
    if (options_.decimals < 1 || options_.decimals > 12)
      fail("BVH writer: decimals {} is outside [1, 12]", options_.decimals);
    for (int f = 0; f < clip_.frame_count(); ++f)
      check_pose(skeleton, clip_.frames[static_cast<std::size_t>(f)],
                 fmt::format("BVH writer: frame {}", f));

    out_ += "HIERARCHY\n";
    for (int j = 0; j < skeleton.size(); ++j) {
      if (skeleton.joint(j).parent < 0) write_joint(j, 0);
    }
    out_ += "MOTION\n";
    fmt::format_to(std::back_inserter(out_), "Frames: {}\nFrame Time: {}\n", clip_.frame_count(),
                   1.0 / clip_.frame_rate);
    write_frames();
    return std::move(out_);
  }

 private:
  void indent(int depth) { out_.append(static_cast<std::size_t>(depth), '\t'); }

  void number(double v) {
    if (std::abs(v) < 0.5 * std::pow(10.0, -options_.decimals)) v = 0.0;  // no "-0.000000"
    fmt::format_to(std::back_inserter(out_), "{:.{}f}", v, options_.decimals);
  }

  void write_vector(const Vec3& v) {
    for (int i = 0; i < 3; ++i) {
      out_ += ' ';
      number(v[i]);
    }
  }

  void write_joint(int index, int depth) {
    const Joint& joint = clip_.skeleton.joint(index);
    order_.push_back(index);
    indent(depth);
    out_ += depth == 0 ? "ROOT " : "JOINT ";
    out_ += joint.name;
    out_ += '\n';
    indent(depth);
    out_ += "{\n";
    indent(depth + 1);
    out_ += "OFFSET";
    write_vector(joint.offset);
    out_ += '\n';
    indent(depth + 1);
    fmt::format_to(std::back_inserter(out_), "CHANNELS {}", joint.channels.size());
    for (Channel channel : joint.channels) {
      out_ += ' ';
      out_ += channel_name(channel);
    }
    out_ += '\n';
    for (int child : clip_.skeleton.children(index)) write_joint(child, depth + 1);
    if (joint.end_site) {
      indent(depth + 1);
      out_ += "End Site\n";
      indent(depth + 1);
      out_ += "{\n";
      indent(depth + 2);
      out_ += "OFFSET";
      write_vector(*joint.end_site);
      out_ += '\n';
      indent(depth + 1);
      out_ += "}\n";
    }
    indent(depth);
    out_ += "}\n";
  }

  void write_frames() {
    const Skeleton& skeleton = clip_.skeleton;
    std::vector<Vec3> previous_angles(static_cast<std::size_t>(skeleton.size()), Vec3::Zero());
    std::vector<EulerOrder> orders;
    for (int j = 0; j < skeleton.size(); ++j) orders.push_back(skeleton.rotation_order(j));
    const double angle_tolerance = 1e-4;  // degrees a missing rotation channel may hide
    const double length_tolerance = 1e-6;
    for (int f = 0; f < clip_.frame_count(); ++f) {
      const Pose& pose = clip_.frames[static_cast<std::size_t>(f)];
      bool first_value = true;
      for (int j : order_) {
        const Joint& joint = skeleton.joint(j);
        const auto ju = static_cast<std::size_t>(j);
        int rotation_channels = 0;
        std::array<bool, 3> has_position{};
        for (Channel channel : joint.channels) {
          if (is_rotation(channel)) {
            ++rotation_channels;
          } else {
            has_position[static_cast<std::size_t>(channel_axis(channel))] = true;
          }
        }
        Vec3 angles = euler_degrees_from_quat(pose.rotations[ju], orders[ju]);
        if (options_.continuous_angles && f > 0) {
          if (rotation_channels == 3) {
            angles = euler_degrees_near(pose.rotations[ju], orders[ju], previous_angles[ju]);
          } else {
            // The alternate Euler solution would move the hidden axes by 180 degrees: only unwrap.
            for (int a = 0; a < rotation_channels; ++a)
              angles[a] += 360.0 * std::round((previous_angles[ju][a] - angles[a]) / 360.0);
          }
        }
        previous_angles[ju] = angles;
        for (int a = rotation_channels; a < 3; ++a) {
          const double hidden = std::remainder(angles[a], 360.0);
          if (std::abs(hidden) > angle_tolerance)
            fail("BVH writer: frame {}: joint '{}' rotates {:.3f} degrees about {} but has no "
                 "such rotation channel", f, joint.name, hidden,
                 axis_letter(a == 0 ? orders[ju].first : a == 1 ? orders[ju].second
                                                                 : orders[ju].third));
        }
        const Vec3& translation = pose.translations[ju];
        for (int a = 0; a < 3; ++a) {
          const double scale = std::max(1.0, std::abs(joint.offset[a]));
          if (!has_position[static_cast<std::size_t>(a)] &&
              std::abs(translation[a] - joint.offset[a]) > length_tolerance * scale)
            fail("BVH writer: frame {}: joint '{}' moves along {} but has no {}position channel",
                 f, joint.name, "XYZ"[a], "XYZ"[a]);
        }
        int rotation_index = 0;
        for (Channel channel : joint.channels) {
          if (!first_value) out_ += ' ';
          first_value = false;
          if (is_rotation(channel)) {
            number(angles[rotation_index++]);
          } else {
            number(translation[static_cast<int>(channel_axis(channel))]);
          }
        }
      }
      out_ += '\n';
    }
  }

  const Clip& clip_;
  const BvhWriteOptions& options_;
  std::string out_;
  std::vector<int> order_;  // joints in the order written (depth first)
};

}  // namespace

Clip parse_bvh(std::string_view text, std::string_view source_name,
               const BvhReadOptions& options) {
  if (!(options.length_scale > 0.0) || !std::isfinite(options.length_scale))
    fail("{}: length_scale {} must be a positive number", source_name, options.length_scale);
  if (trim(text).empty() || trim(text) == "\xEF\xBB\xBF") fail("{}:1: the file is empty", source_name);
  Lexer lexer(text, source_name);
  Clip clip;
  clip.skeleton = HierarchyParser(lexer, options.length_scale).parse();
  parse_motion(lexer, clip.skeleton, options.length_scale, clip);
  return clip;
}

Clip read_bvh(const std::filesystem::path& path, const BvhReadOptions& options) {
  const std::string text = read_text_file(path, options.max_file_bytes);
  return parse_bvh(text, path.string(), options);
}

std::string format_bvh(const Clip& clip, const BvhWriteOptions& options) {
  return Writer(clip, options).write();
}

void write_bvh(const std::filesystem::path& path, const Clip& clip,
               const BvhWriteOptions& options) {
  write_text_file(path, format_bvh(clip, options));
}

}  // namespace orate::motion
