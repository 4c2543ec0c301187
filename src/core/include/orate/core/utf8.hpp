// UTF-8 helpers. Text offsets in orate are byte offsets into the UTF-8 input unless named
// otherwise.
//
//   if (auto bad = orate::utf8::first_invalid(text)) fail("invalid UTF-8 at byte {}", *bad);
//   for (auto [cp, offset, length] : orate::utf8::decode(text)) ...
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace orate::utf8 {

struct CodePoint {
  char32_t value;
  std::size_t offset;  // byte offset in the source
  std::size_t length;  // bytes
};

// Byte offset of the first invalid sequence (overlong, surrogate, truncated, > U+10FFFF), if any.
std::optional<std::size_t> first_invalid(std::string_view text);

// Decodes valid UTF-8 (call first_invalid first); invalid bytes decode as U+FFFD.
std::vector<CodePoint> decode(std::string_view text);

void append(std::string& out, char32_t cp);

// Character classes used by tokenisers.
bool is_cjk(char32_t cp);
bool is_letter_or_digit(char32_t cp);  // any script; CJK ideographs count as letters
bool is_space(char32_t cp);

}  // namespace orate::utf8
