#include <gtest/gtest.h>

#include "orate/text/normalize.hpp"

namespace orate::text {
namespace {

TEST(Normalize, FoldsCaseWidthAndApostrophes) {
  EXPECT_EQ(fold("HeLLo"), "hello");
  EXPECT_EQ(fold("ＨＩ"), "hi");
  EXPECT_EQ(fold("don\xE2\x80\x99t"), "don't");
  EXPECT_EQ(fold("Äpfel"), "äpfel");
}

TEST(Normalize, NumbersInDigitsWordsOrdinalsAndMandarin) {
  struct Case { const char* word; long long value; bool ordinal; };
  const Case cases[] = {{"3", 3, false},     {"1,000", 1000, false}, {"３", 3, false},
                        {"2nd", 2, true},    {"21st", 21, true},     {"three", 3, false},
                        {"third", 3, true},  {"twenty-one", 21, false}, {"fifth", 5, true},
                        {"三", 3, false},    {"两", 2, false},       {"十三", 13, false},
                        {"二十", 20, false}, {"第三", 3, true},      {"一百零五", 105, false}};
  for (const auto& c : cases) {
    auto n = number_value(c.word);
    ASSERT_TRUE(n) << c.word;
    EXPECT_EQ(n->value, c.value) << c.word;
    EXPECT_EQ(n->ordinal, c.ordinal) << c.word;
  }
  for (const char* word : {"3.5", "hello", "3x", "", "个"}) EXPECT_FALSE(number_value(word)) << word;
}

TEST(Normalize, SpokenForms) {
  EXPECT_EQ(number_to_words(0), "zero");
  EXPECT_EQ(number_to_words(21), "twenty-one");
  EXPECT_EQ(number_to_words(1234), "one thousand two hundred thirty-four");
  EXPECT_EQ(number_to_words(2, true), "second");
  EXPECT_EQ(number_to_words(40, true), "fortieth");
  EXPECT_EQ(number_to_words(23, true), "twenty-third");
  EXPECT_EQ(spoken_form("3"), "three");
  EXPECT_EQ(spoken_form("2nd"), "second");
  EXPECT_EQ(spoken_form("Dr."), "doctor");
  EXPECT_EQ(spoken_form("Hello"), "hello");
  EXPECT_EQ(abbreviation_expansion("e.g"), "for example");
  EXPECT_TRUE(abbreviation_expansion("cat").empty());
}

}  // namespace
}  // namespace orate::text
