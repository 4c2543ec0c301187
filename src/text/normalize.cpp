#include "orate/text/normalize.hpp"

#include <array>
#include <utility>

#include "orate/core/utf8.hpp"

namespace orate::text {

namespace {

constexpr std::array<std::string_view, 20> kUnits = {
    "zero",    "one",     "two",       "three",    "four",    "five",    "six",
    "seven",   "eight",   "nine",      "ten",      "eleven",  "twelve",  "thirteen",
    "fourteen", "fifteen", "sixteen",  "seventeen", "eighteen", "nineteen"};
constexpr std::array<std::string_view, 10> kTens = {"",      "",      "twenty",  "thirty", "forty",
                                                    "fifty", "sixty", "seventy", "eighty", "ninety"};

// Ordinal forms of the words a cardinal can end with.
std::string ordinal_of_word(std::string_view word) {
  static const std::pair<std::string_view, std::string_view> irregular[] = {
      {"one", "first"}, {"two", "second"}, {"three", "third"}, {"five", "fifth"},
      {"eight", "eighth"}, {"nine", "ninth"}, {"twelve", "twelfth"}};
  for (auto [cardinal, ordinal] : irregular)
    if (word == cardinal) return std::string(ordinal);
  if (word.ends_with("y")) return std::string(word.substr(0, word.size() - 1)) + "ieth";
  return std::string(word) + "th";
}

std::string below_thousand(long long n) {
  std::string out;
  if (n >= 100) {
    out = std::string(kUnits[n / 100]) + " hundred";
    n %= 100;
    if (n) out += " ";
  }
  if (n >= 20) {
    out += kTens[n / 10];
    if (n % 10) out += "-" + std::string(kUnits[n % 10]);
  } else if (n > 0 || out.empty()) {
    out += kUnits[n];
  }
  return out;
}

std::optional<long long> english_number_word(std::string_view w, bool& ordinal) {
  for (long long n = 0; n < 20; ++n) {
    if (w == kUnits[n]) return n;
    if (w == ordinal_of_word(kUnits[n])) return ordinal = true, n;
  }
  for (long long t = 2; t < 10; ++t) {
    if (w == kTens[t]) return t * 10;
    if (w == ordinal_of_word(kTens[t])) return ordinal = true, t * 10;
  }
  // "twenty-one", "forty-second"
  if (auto dash = w.find('-'); dash != std::string_view::npos) {
    bool tens_ordinal = false, unit_ordinal = false;
    auto tens = english_number_word(w.substr(0, dash), tens_ordinal);
    auto unit = english_number_word(w.substr(dash + 1), unit_ordinal);
    if (tens && unit && !tens_ordinal && *tens >= 20 && *tens % 10 == 0 && *unit > 0 && *unit < 10)
      return ordinal = unit_ordinal, *tens + *unit;
  }
  static const std::pair<std::string_view, long long> scales[] = {
      {"hundred", 100}, {"thousand", 1000}, {"million", 1000000}, {"billion", 1000000000}};
  for (auto [name, value] : scales) {
    if (w == name) return value;
    if (w == std::string(name) + "th") return ordinal = true, value;
  }
  return std::nullopt;
}

int han_digit(char32_t c) {
  switch (c) {
    case U'零': case U'〇': return 0;
    case U'一': case U'壹': return 1;
    case U'二': case U'两': case U'贰': case U'俩': return 2;
    case U'三': case U'叁': return 3;
    case U'四': case U'肆': return 4;
    case U'五': case U'伍': return 5;
    case U'六': case U'陆': return 6;
    case U'七': case U'柒': return 7;
    case U'八': case U'捌': return 8;
    case U'九': case U'玖': return 9;
    default: return -1;
  }
}

// 三, 十三, 二十, 一百零五, 两千; 第三. Returns nothing unless every character is a numeral.
std::optional<NumberValue> han_number(std::string_view word) {
  auto cps = utf8::decode(word);
  NumberValue out;
  std::size_t i = 0;
  if (!cps.empty() && cps[0].value == U'第') out.ordinal = true, i = 1;
  if (i >= cps.size()) return std::nullopt;
  long long total = 0, section = 0, digit = -1;
  for (; i < cps.size(); ++i) {
    char32_t c = cps[i].value;
    if (c >= '0' && c <= '9') {
      digit = (digit < 0 ? 0 : digit) * 10 + (c - '0');
      continue;
    }
    int d = han_digit(c);
    if (d >= 0) {
      digit = d;
      continue;
    }
    long long unit = c == U'十' || c == U'拾' ? 10 : c == U'百' || c == U'佰' ? 100
                     : c == U'千' || c == U'仟' ? 1000 : c == U'万' ? 10000 : c == U'亿' ? 100000000 : 0;
    if (!unit) return std::nullopt;
    if (unit >= 10000) {
      total = (total + section + std::max(digit, 0LL)) * unit;
      section = 0;
    } else {
      section += (digit < 0 ? 1 : digit) * unit;
    }
    digit = -1;
  }
  out.value = total + section + std::max(digit, 0LL);
  return out;
}

}  // namespace

std::string fold(std::string_view word) {
  std::string out;
  out.reserve(word.size());
  for (const auto& cp : utf8::decode(word)) {
    char32_t c = cp.value;
    if (c >= 0xFF01 && c <= 0xFF5E) c -= 0xFEE0;  // full-width ASCII
    if (c == 0x2019 || c == 0x2018 || c == 0x02BC) c = '\'';
    if ((c >= 'A' && c <= 'Z') || (c >= 0xC0 && c <= 0xDE && c != 0xD7)) c += 32;
    utf8::append(out, c);
  }
  return out;
}

std::optional<NumberValue> number_value(std::string_view word) {
  if (word.empty()) return std::nullopt;
  auto folded = fold(word);
  // Digits, with thousands separators; "2nd", "21st".
  std::size_t i = 0;
  long long value = 0;
  bool any = false;
  for (; i < folded.size(); ++i) {
    char c = folded[i];
    if (c >= '0' && c <= '9') {
      if (value > 100000000000LL) return std::nullopt;
      value = value * 10 + (c - '0');
      any = true;
    } else if (c == ',' && any && i + 1 < folded.size()) {
      continue;
    } else {
      break;
    }
  }
  if (any) {
    auto rest = std::string_view(folded).substr(i);
    if (rest.empty()) return NumberValue{value, false};
    if (rest == "st" || rest == "nd" || rest == "rd" || rest == "th") return NumberValue{value, true};
    return std::nullopt;
  }
  bool ordinal = false;
  if (auto n = english_number_word(folded, ordinal)) return NumberValue{*n, ordinal};
  if (utf8::is_cjk(utf8::decode(folded).front().value)) return han_number(folded);
  return std::nullopt;
}

std::string number_to_words(long long n, bool ordinal) {
  if (n < 0 || n >= 1000000000000LL) return std::to_string(n);
  std::string out;
  static const std::pair<long long, std::string_view> scales[] = {
      {1000000000, "billion"}, {1000000, "million"}, {1000, "thousand"}};
  for (auto [scale, name] : scales) {
    if (n >= scale) {
      out += (out.empty() ? "" : " ") + below_thousand(n / scale) + " " + std::string(name);
      n %= scale;
    }
  }
  if (n > 0 || out.empty()) out += (out.empty() ? "" : " ") + below_thousand(n);
  if (!ordinal) return out;
  // The last word (after a space or hyphen) takes the ordinal form.
  auto cut = out.find_last_of(" -");
  std::size_t start = cut == std::string::npos ? 0 : cut + 1;
  return out.substr(0, start) + ordinal_of_word(std::string_view(out).substr(start));
}

std::string_view abbreviation_expansion(std::string_view folded) {
  static const std::pair<std::string_view, std::string_view> table[] = {
      {"mr", "mister"},   {"mrs", "missus"},     {"ms", "miz"},          {"dr", "doctor"},
      {"prof", "professor"}, {"st", "saint"},    {"jr", "junior"},       {"sr", "senior"},
      {"vs", "versus"},   {"etc", "et cetera"},  {"e.g", "for example"}, {"i.e", "that is"},
      {"approx", "approximately"}, {"fig", "figure"},  {"mt", "mount"},
      {"inc", "incorporated"}, {"ltd", "limited"}, {"co", "company"},    {"dept", "department"},
      {"a.m", "a m"},     {"p.m", "p m"},        {"u.s", "u s"}};
  for (auto [abbreviation, expansion] : table)
    if (folded == abbreviation) return expansion;
  return {};
}

std::string spoken_form(std::string_view word) {
  if (auto n = number_value(word)) {
    auto folded = fold(word);
    if (!folded.empty() && folded[0] >= '0' && folded[0] <= '9')
      return number_to_words(n->value, n->ordinal);
  }
  auto folded = fold(word);
  auto bare = std::string_view(folded);
  if (bare.ends_with(".")) bare.remove_suffix(1);
  if (auto expansion = abbreviation_expansion(bare); !expansion.empty() && folded.ends_with("."))
    return std::string(expansion);
  return folded;
}

}  // namespace orate::text
