// Text checks, tokenisation and language detection: the part of text/ the speech front end needs.
//
//   orate::text::check_text(text, "--text");            // throws on empty, invalid UTF-8, too long
//   for (const auto& token : orate::text::tokenize(text)) ... token.text, token.begin, token.end
//   auto language = orate::text::detect_language(text);  // "cmn" when the text has CJK, else "en-us"
//
// Word tokens are runs of letters and digits (apostrophes and hyphens inside a word are kept:
// "don't", "well-known"); each CJK ideograph is a token of its own here, as the speech engines
// read them (analysis.hpp segments Mandarin into dictionary words). Offsets are bytes into the
// UTF-8 input. Phrases, sentences and tags: analysis.hpp.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace orate::text {

enum class TokenKind { word, number, punctuation };

struct Token {
  std::string text;
  TokenKind kind = TokenKind::word;
  std::size_t begin = 0;  // byte offsets in the input
  std::size_t end = 0;
};

// Throws orate::Error, naming `what` (e.g. "--text" or a file name), for empty or whitespace-only
// text, invalid UTF-8 (with the byte offset), text longer than max_bytes, and text with nothing
// to say (only punctuation, symbols or emoji).
void check_text(std::string_view text, std::string_view what, std::size_t max_bytes);

std::vector<Token> tokenize(std::string_view text);
std::vector<Token> words_of(std::string_view text);  // the word and number tokens only

// "cmn" if the text contains CJK ideographs, else "en-us".
std::string detect_language(std::string_view text);


}  // namespace orate::text
