#include <gtest/gtest.h>

#include "orate/core/error.hpp"
#include "orate/text/tokenize.hpp"

namespace orate::text {
namespace {

std::vector<std::string> texts(const std::vector<Token>& tokens) {
  std::vector<std::string> out;
  for (const auto& t : tokens) out.push_back(t.text);
  return out;
}

TEST(Tokenize, EnglishWordsKeepApostrophesAndOffsets) {
  std::string text = "Don't stop, it's 3.5 times 1,000!";
  auto words = words_of(text);
  EXPECT_EQ(texts(words),
            (std::vector<std::string>{"Don't", "stop", "it's", "3.5", "times", "1,000"}));
  for (const auto& w : words) EXPECT_EQ(text.substr(w.begin, w.end - w.begin), w.text);
  EXPECT_EQ(words[3].kind, TokenKind::number);
}

TEST(Tokenize, CjkIdeographsAreTokensOfTheirOwn) {
  auto words = words_of("你好，我有3个");
  EXPECT_EQ(texts(words), (std::vector<std::string>{"你", "好", "我", "有", "3", "个"}));
  EXPECT_EQ(words[2].begin, 9u);  // after 你好 (6 bytes) and the full-width comma (3 bytes)
}

TEST(Tokenize, PunctuationAndEmojiAreNotWords) {
  EXPECT_TRUE(words_of("?!... --- \xF0\x9F\x98\x80").empty());
}

TEST(CheckText, RejectsWhatCannotBeSpoken) {
  const std::string cases[] = {"", "   \n\t ", "?!...", "\xF0\x9F\x98\x80\xF0\x9F\x8E\x89",
                               "bad \xFF byte"};
  for (const auto& text : cases) EXPECT_THROW(check_text(text, "--text", 1000), Error) << text;
  EXPECT_THROW(check_text(std::string(2000, 'a'), "--text", 1000), Error);
  EXPECT_NO_THROW(check_text("Hello.", "--text", 1000));
}

TEST(CheckText, MessagesNameTheInput) {
  try {
    check_text("bad \xFF", "notes.txt", 1000);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "notes.txt: invalid UTF-8 at byte 4");
  }
}

TEST(DetectLanguage, CjkMeansMandarin) {
  EXPECT_EQ(detect_language("Hello"), "en-us");
  EXPECT_EQ(detect_language("我有三个想法"), "cmn");
}

}  // namespace
}  // namespace orate::text
