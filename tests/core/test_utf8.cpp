#include <gtest/gtest.h>

#include "orate/core/utf8.hpp"

namespace orate::utf8 {
namespace {

TEST(Utf8, ValidTextHasNoInvalidByte) {
  EXPECT_FALSE(first_invalid("hello"));
  EXPECT_FALSE(first_invalid("你好，世界"));
  EXPECT_FALSE(first_invalid("emoji \xF0\x9F\x98\x80"));
}

TEST(Utf8, InvalidSequencesAreFoundAtTheirOffset) {
  struct Case {
    const char* bytes;
    std::size_t offset;
  };
  const Case cases[] = {
      {"ab\xFF", 2},            // not a lead byte
      {"a\xC3", 1},             // truncated two-byte sequence
      {"\xC0\xAF", 0},          // overlong '/'
      {"x\xED\xA0\x80", 1},     // UTF-16 surrogate
      {"\xF4\x90\x80\x80", 0},  // above U+10FFFF
      {"ok\xE4\xBD", 2},        // truncated three-byte sequence
  };
  for (const auto& c : cases) {
    auto bad = first_invalid(c.bytes);
    ASSERT_TRUE(bad) << c.bytes;
    EXPECT_EQ(*bad, c.offset);
  }
}

TEST(Utf8, DecodeGivesCodePointsAndOffsets) {
  auto cps = decode("a你b");
  ASSERT_EQ(cps.size(), 3u);
  EXPECT_EQ(cps[1].value, U'你');
  EXPECT_EQ(cps[1].offset, 1u);
  EXPECT_EQ(cps[1].length, 3u);
  EXPECT_EQ(cps[2].offset, 4u);
}

TEST(Utf8, AppendRoundTrips) {
  std::string out;
  for (char32_t cp : {U'a', U'é', U'你', U'\U0001F600'}) append(out, cp);
  auto cps = decode(out);
  ASSERT_EQ(cps.size(), 4u);
  EXPECT_EQ(cps[3].value, U'\U0001F600');
}

TEST(Utf8, CharacterClasses) {
  EXPECT_TRUE(is_cjk(U'三'));
  EXPECT_FALSE(is_cjk(U'a'));
  EXPECT_TRUE(is_letter_or_digit(U'é'));
  EXPECT_FALSE(is_letter_or_digit(U'\U0001F600'));
  EXPECT_FALSE(is_letter_or_digit(U'，'));
  EXPECT_TRUE(is_space(U'\u3000'));
}

}  // namespace
}  // namespace orate::utf8
