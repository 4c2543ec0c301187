#include "orate/text/markup.hpp"

#include <cctype>
#include <cstdlib>

#include "orate/core/strings.hpp"
#include "orate/core/error.hpp"
#include "orate/core/utf8.hpp"

namespace orate::text {

namespace {

constexpr std::string_view kKnown =
    "known: [gesture:KIND], [emotion:TAG 0.7], [/emotion], [pause 400ms], *word*, "
    "<break time=\"400ms\"/>, <emphasis>...</emphasis>; write \\[ \\* \\< for the characters";
constexpr double kMaxPauseSeconds = 10.0;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
bool is_word_char(unsigned char c) { return std::isalnum(c) || c >= 0x80; }

// "400ms", "400 ms", "1.5s", "2 s": seconds, or nullopt.
std::optional<double> parse_duration(std::string_view s) {
  s = trim_ascii(s);
  std::string number;
  std::size_t i = 0;
  while (i < s.size() && (std::isdigit(static_cast<unsigned char>(s[i])) || s[i] == '.'))
    number += s[i++];
  if (number.empty()) return std::nullopt;
  auto unit = trim_ascii(s.substr(i));
  char* stop = nullptr;
  double value = std::strtod(number.c_str(), &stop);
  if (*stop != '\0') return std::nullopt;
  if (unit == "ms") return value / 1000.0;
  if (unit == "s") return value;
  return std::nullopt;
}

class Parser {
 public:
  Parser(std::string_view input, std::string_view what) : in_(input), what_(what) {
    out_.what = std::string(what);
  }

  Markup run() {
    if (auto bad = utf8::first_invalid(in_)) fail("{}: invalid UTF-8 at byte {}", what_, *bad);
    for (std::size_t i = 0; i < in_.size();) {
      char c = in_[i];
      if (c == '\\' && i + 1 < in_.size() && std::string_view("[]*<>\\").find(in_[i + 1]) !=
                                                  std::string_view::npos) {
        out_.text += in_[i + 1];
        i += 2;
      } else if (c == '[') {
        i = bracket(i);
      } else if (c == '<' && i + 1 < in_.size() &&
                 (std::isalpha(static_cast<unsigned char>(in_[i + 1])) || in_[i + 1] == '/')) {
        i = angle(i);
      } else if (c == '*' && star(i)) {
        ++i;
      } else if (c == ']') {
        fail("{}: ']' without an opening '[' at byte {} ({})", what_, i, kKnown);
      } else {
        out_.text += c;
        ++i;
      }
    }
    if (emphasis_open_)
      fail("{}: unbalanced {} at byte {}: no closing {}", what_,
           emphasis_star_ ? "'*'" : "'<emphasis>'", emphasis_source_,
           emphasis_star_ ? "'*'" : "'</emphasis>'");
    return std::move(out_);
  }

 private:
  // After markup is removed, a space on both sides would leave two.
  std::size_t after_markup(std::size_t next) {
    bool space_before = out_.text.empty() || is_space(out_.text.back());
    while (space_before && next < in_.size() && (in_[next] == ' ' || in_[next] == '\t')) ++next;
    return next;
  }

  [[noreturn]] void unknown(std::size_t at, std::string_view markup) {
    fail("{}: unknown markup '{}' at byte {} ({})", what_, markup, at, kKnown);
  }

  std::size_t bracket(std::size_t at) {
    auto close = in_.find(']', at + 1);
    auto reopen = in_.find('[', at + 1);
    if (close == std::string_view::npos || (reopen != std::string_view::npos && reopen < close))
      fail("{}: unclosed '[' at byte {} ({})", what_, at, kKnown);
    auto whole = in_.substr(at, close - at + 1);
    auto body = trim_ascii(in_.substr(at + 1, close - at - 1));
    auto name_end = body.find_first_of(": ");
    auto name = ascii_lower(body.substr(0, name_end));
    auto arg = name_end == std::string_view::npos ? std::string_view{} : trim_ascii(body.substr(name_end + 1));
    char separator = name_end == std::string_view::npos ? '\0' : body[name_end];
    if (name == "gesture" && separator == ':') {
      auto value = ascii_lower(arg);
      bool valid = !value.empty();
      for (char ch : value) valid &= std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-';
      if (!valid) fail("{}: '{}' at byte {} needs a gesture kind or clip name", what_, whole, at);
      MarkupGesture gesture{at, out_.text.size(), SemanticKind::clip, {}};
      if (auto kind = semantic_kind_named(value)) gesture.kind = *kind;
      else gesture.clip = value;
      out_.gestures.push_back(std::move(gesture));
    } else if (name == "emotion" && separator == ':') {
      auto space = arg.find(' ');
      auto tag_name = ascii_lower(arg.substr(0, space));
      MarkupEmotion emotion{at, out_.text.size(), std::string_view::npos, std::nullopt, 0.7};
      if (tag_name != "neutral") {
        auto tag = intention_tag_named(tag_name);
        if (!tag)
          fail("{}: unknown emotion '{}' in '{}' at byte {} (tags: happiness sadness anger fear "
               "surprise disgust emphasis neutral)", what_, tag_name, whole, at);
        emotion.tag = *tag;
      }
      if (space != std::string_view::npos) {
        std::string number(trim_ascii(arg.substr(space + 1)));
        char* stop = nullptr;
        double value = std::strtod(number.c_str(), &stop);
        if (number.empty() || *stop != '\0' || !(value >= 0.0 && value <= 1.0))
          fail("{}: intensity '{}' in '{}' at byte {} is not a number in [0, 1]", what_, number,
               whole, at);
        emotion.intensity = value;
      }
      close_emotion();
      out_.emotions.push_back(emotion);
      emotion_open_ = true;
    } else if (name == "/emotion" && arg.empty()) {
      if (!emotion_open_) fail("{}: '[/emotion]' at byte {} closes no [emotion:...]", what_, at);
      close_emotion();
    } else if (name == "pause") {
      add_pause(at, whole, parse_duration(arg));
    } else {
      unknown(at, whole);
    }
    return after_markup(close + 1);
  }

  void close_emotion() {
    if (emotion_open_) out_.emotions.back().end = out_.text.size();
    emotion_open_ = false;
  }

  void add_pause(std::size_t at, std::string_view whole, std::optional<double> seconds) {
    if (!seconds || *seconds <= 0.0 || *seconds > kMaxPauseSeconds)
      fail("{}: '{}' at byte {} needs a duration in (0, 10] s, such as 400ms or 1.5s", what_,
           whole, at);
    out_.pauses.push_back({at, out_.text.size(), *seconds});
  }

  // SSML: <break time="400ms"/>, <break strength="strong"/>, <emphasis>, </emphasis>, <speak>.
  std::size_t angle(std::size_t at) {
    auto close = in_.find('>', at + 1);
    if (close == std::string_view::npos)
      fail("{}: unclosed '<' at byte {} ({})", what_, at, kKnown);
    auto whole = in_.substr(at, close - at + 1);
    auto body = trim_ascii(in_.substr(at + 1, close - at - 1));
    bool self_closing = !body.empty() && body.back() == '/';
    if (self_closing) body = trim_ascii(body.substr(0, body.size() - 1));
    auto name_end = body.find_first_of(" \t");
    auto name = ascii_lower(body.substr(0, name_end));
    auto attributes = name_end == std::string_view::npos ? std::string_view{} : body.substr(name_end);
    auto attribute = [&](std::string_view key) -> std::optional<std::string> {
      auto k = attributes.find(std::string(key) + "=");
      if (k == std::string_view::npos) return std::nullopt;
      auto v = attributes.substr(k + key.size() + 1);
      if (v.empty() || (v[0] != '"' && v[0] != '\'')) return std::string{};
      auto end = v.find(v[0], 1);
      if (end == std::string_view::npos) return std::string{};
      return std::string(v.substr(1, end - 1));
    };
    if (name == "break") {
      if (auto time = attribute("time")) {
        add_pause(at, whole, parse_duration(*time));
      } else {
        auto strength = attribute("strength").value_or("medium");
        static const std::pair<std::string_view, double> strengths[] = {
            {"x-weak", 0.1}, {"weak", 0.2}, {"medium", 0.4}, {"strong", 0.7}, {"x-strong", 1.2}};
        double seconds = -1.0;
        for (auto [key, value] : strengths)
          if (strength == key) seconds = value;
        if (strength == "none") return after_markup(close + 1);
        add_pause(at, whole, seconds > 0 ? std::optional<double>(seconds) : std::nullopt);
      }
    } else if (name == "emphasis" && !self_closing) {
      open_emphasis(at, false);
    } else if (name == "/emphasis") {
      if (!emphasis_open_ || emphasis_star_)
        fail("{}: '</emphasis>' at byte {} closes no <emphasis>", what_, at);
      close_emphasis();
    } else if (name == "speak" || name == "/speak") {
      // The SSML root element: nothing to do.
    } else {
      unknown(at, whole);
    }
    return after_markup(close + 1);
  }

  void open_emphasis(std::size_t at, bool star) {
    if (emphasis_open_)
      fail("{}: emphasis inside emphasis at byte {} (close the first one)", what_, at);
    emphasis_open_ = true;
    emphasis_star_ = star;
    emphasis_source_ = at;
    out_.emphases.push_back({at, out_.text.size(), 0});
  }

  void close_emphasis() {
    out_.emphases.back().end = out_.text.size();
    if (out_.emphases.back().end == out_.emphases.back().begin)
      fail("{}: empty emphasis at byte {}", what_, emphasis_source_);
    emphasis_open_ = false;
  }

  // '*' opens emphasis before a word (not inside one: "2*3"), closes it after one; any other
  // '*' is a literal character.
  bool star(std::size_t at) {
    const unsigned char space = ' ';
    unsigned char prev = at > 0 ? static_cast<unsigned char>(in_[at - 1]) : space;
    unsigned char next = at + 1 < in_.size() ? static_cast<unsigned char>(in_[at + 1]) : space;
    if (emphasis_open_ && emphasis_star_ && !is_space(static_cast<char>(prev)) &&
        !is_word_char(next)) {
      close_emphasis();
      return true;
    }
    if (!emphasis_open_ && !is_word_char(prev) && prev != '*' && is_word_char(next)) {
      open_emphasis(at, true);
      return true;
    }
    if (emphasis_open_ && emphasis_star_ && !is_word_char(prev) && is_word_char(next))
      fail("{}: emphasis inside emphasis at byte {} (close the first one)", what_, at);
    return false;
  }

  std::string_view in_;
  std::string_view what_;
  Markup out_;
  bool emotion_open_ = false;
  bool emphasis_open_ = false;
  bool emphasis_star_ = false;
  std::size_t emphasis_source_ = 0;
};

}  // namespace

Markup parse_markup(std::string_view input, std::string_view what) {
  return Parser(input, what).run();
}

Markup plain_text(std::string_view input) {
  Markup markup;
  markup.text = std::string(input);
  markup.what = "text";
  return markup;
}

}  // namespace orate::text
