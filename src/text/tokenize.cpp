#include "orate/text/tokenize.hpp"

#include "orate/core/error.hpp"
#include "orate/core/utf8.hpp"

namespace orate::text {

namespace {

bool is_word_joiner(char32_t cp) { return cp == '\'' || cp == 0x2019 || cp == '-'; }

bool is_digit(char32_t cp) { return (cp >= '0' && cp <= '9') || (cp >= 0xFF10 && cp <= 0xFF19); }

}  // namespace

void check_text(std::string_view text, std::string_view what, std::size_t max_bytes) {
  if (text.size() > max_bytes)
    fail("{}: text is {} bytes, more than the limit of {} bytes; split it into parts", what,
         text.size(), max_bytes);
  if (auto bad = utf8::first_invalid(text)) fail("{}: invalid UTF-8 at byte {}", what, *bad);
  bool any_visible = false;
  for (const auto& cp : utf8::decode(text)) {
    if (!utf8::is_space(cp.value)) any_visible = true;
  }
  if (!any_visible) fail("{}: text is empty", what);
  if (words_of(text).empty())
    fail("{}: text has no words to speak (only punctuation, symbols or emoji)", what);
}

std::vector<Token> tokenize(std::string_view text) {
  std::vector<Token> tokens;
  auto cps = utf8::decode(text);
  for (std::size_t i = 0; i < cps.size();) {
    char32_t cp = cps[i].value;
    if (utf8::is_space(cp)) {
      ++i;
      continue;
    }
    std::size_t begin = cps[i].offset;
    if (utf8::is_cjk(cp)) {
      tokens.push_back({std::string(text.substr(begin, cps[i].length)), TokenKind::word, begin,
                        begin + cps[i].length});
      ++i;
      continue;
    }
    if (utf8::is_letter_or_digit(cp)) {
      std::size_t j = i;
      bool all_digits = true;
      while (j < cps.size()) {
        char32_t c = cps[j].value;
        bool inside = utf8::is_letter_or_digit(c) && !utf8::is_cjk(c);
        // A joiner stays in the word only between two letters/digits ("don't", "e-mail").
        bool joiner = is_word_joiner(c) && j + 1 < cps.size() && j > i &&
                      utf8::is_letter_or_digit(cps[j + 1].value) && !utf8::is_cjk(cps[j + 1].value);
        // Digit groups and decimals stay in a number ("1,000", "3.5").
        bool number_mark = (c == ',' || c == '.') && all_digits && j > i && j + 1 < cps.size() &&
                           is_digit(cps[j + 1].value);
        if (!inside && !joiner && !number_mark) break;
        if (inside && !is_digit(c)) all_digits = false;
        ++j;
      }
      std::size_t end = j < cps.size() ? cps[j].offset : text.size();
      tokens.push_back({std::string(text.substr(begin, end - begin)),
                        all_digits ? TokenKind::number : TokenKind::word, begin, end});
      i = j;
      continue;
    }
    tokens.push_back({std::string(text.substr(begin, cps[i].length)), TokenKind::punctuation,
                      begin, begin + cps[i].length});
    ++i;
  }
  return tokens;
}

std::vector<Token> words_of(std::string_view text) {
  std::vector<Token> words;
  for (auto& token : tokenize(text)) {
    if (token.kind != TokenKind::punctuation) words.push_back(std::move(token));
  }
  return words;
}

std::string detect_language(std::string_view text) {
  for (const auto& cp : utf8::decode(text)) {
    if (utf8::is_cjk(cp.value)) return "cmn";
  }
  return "en-us";
}

}  // namespace orate::text
