#include <gtest/gtest.h>

#include "orate/core/error.hpp"
#include "orate/text/analysis.hpp"
#include "orate/text/markup.hpp"

namespace orate::text {
namespace {

std::string error_of(std::string_view input) {
  try {
    parse_markup(input, "--text");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Markup, IsStrippedAndKeptAsForcedTags) {
  auto m = parse_markup("Look [gesture:left]there. [pause 400ms] *Now* [emotion:happiness 0.9]go!",
                        "--text");
  EXPECT_EQ(m.text, "Look there. Now go!");
  ASSERT_EQ(m.gestures.size(), 1u);
  EXPECT_EQ(m.gestures[0].kind, SemanticKind::left);
  EXPECT_EQ(m.gestures[0].at, 5u);
  ASSERT_EQ(m.pauses.size(), 1u);
  EXPECT_DOUBLE_EQ(m.pauses[0].seconds, 0.4);
  EXPECT_EQ(m.pauses[0].at, 12u);
  ASSERT_EQ(m.emphases.size(), 1u);
  EXPECT_EQ(m.text.substr(m.emphases[0].begin, m.emphases[0].end - m.emphases[0].begin), "Now");
  ASSERT_EQ(m.emotions.size(), 1u);
  EXPECT_EQ(m.emotions[0].tag, IntentionTag::happiness);
  EXPECT_DOUBLE_EQ(m.emotions[0].intensity, 0.9);
}

TEST(Markup, SsmlBreakAndEmphasis) {
  auto m = parse_markup("<speak>Wait<break time=\"1.5s\"/> for <emphasis>this</emphasis>.<break/></speak>",
                        "--text");
  EXPECT_EQ(m.text, "Wait for this.");
  ASSERT_EQ(m.pauses.size(), 2u);
  EXPECT_DOUBLE_EQ(m.pauses[0].seconds, 1.5);
  EXPECT_DOUBLE_EQ(m.pauses[1].seconds, 0.4);  // medium strength
  ASSERT_EQ(m.emphases.size(), 1u);
}

TEST(Markup, LiteralCharactersAndEscapes) {
  EXPECT_EQ(parse_markup("5 * 3 = 15, 2*3 too", "t").text, "5 * 3 = 15, 2*3 too");
  EXPECT_EQ(parse_markup("a \\[b\\] \\*c\\* x < y", "t").text, "a [b] *c* x < y");
  EXPECT_EQ(plain_text("[gesture:left] *x*").text, "[gesture:left] *x*");
}

TEST(Markup, ClipNamesAndNeutral) {
  auto m = parse_markup("[gesture:wave_big]Hi. [emotion:neutral]Fine[/emotion].", "t");
  EXPECT_EQ(m.gestures[0].kind, SemanticKind::clip);
  EXPECT_EQ(m.gestures[0].clip, "wave_big");
  EXPECT_FALSE(m.emotions[0].tag);
  EXPECT_EQ(m.text.substr(m.emotions[0].begin, m.emotions[0].end - m.emotions[0].begin), "Fine");
}

// Each bad input: a one-line message naming the input, the markup and the byte offset.
TEST(Markup, BadMarkupIsAnErrorWithItsPosition) {
  struct Case { const char* input; const char* message; };
  const Case cases[] = {
      {"Hi [wave] there", "--text: unknown markup '[wave]' at byte 3"},
      {"Hi [gesture:left there", "--text: unclosed '[' at byte 3"},
      {"Hi ] there", "--text: ']' without an opening '[' at byte 3"},
      {"Hi *there", "--text: unbalanced '*' at byte 3: no closing '*'"},
      {"<emphasis>Hi", "--text: unbalanced '<emphasis>' at byte 0"},
      {"Hi</emphasis>", "--text: '</emphasis>' at byte 2 closes no <emphasis>"},
      {"Hi [/emotion]", "--text: '[/emotion]' at byte 3 closes no [emotion:...]"},
      {"[emotion:joy] Hi", "--text: unknown emotion 'joy' in '[emotion:joy]' at byte 0"},
      {"[emotion:fear 2] Hi", "--text: intensity '2' in '[emotion:fear 2]' at byte 0 is not a number in [0, 1]"},
      {"Hi [pause 20s]", "--text: '[pause 20s]' at byte 3 needs a duration in (0, 10] s"},
      {"Hi [pause soon]", "--text: '[pause soon]' at byte 3 needs a duration"},
      {"Hi <prosody rate=\"slow\">", "--text: unknown markup '<prosody rate=\"slow\">' at byte 3"},
      {"Hi <break", "--text: unclosed '<' at byte 3"},
      {"[gesture:] Hi", "--text: '[gesture:]' at byte 0 needs a gesture kind or clip name"},
      {"bad \xFF", "--text: invalid UTF-8 at byte 4"},
  };
  for (const auto& c : cases) {
    auto message = error_of(c.input);
    EXPECT_TRUE(message.starts_with(c.message)) << c.input << " -> " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
}

TEST(Markup, GestureWithoutAWordIsAnError) {
  auto markup = parse_markup("Hello [gesture:left]", "--text");
  EXPECT_THROW(analyze_text(markup), Error);
}

TEST(Markup, MarkupOnlyLeavesNoWords) {
  auto markup = parse_markup("[pause 400ms] <break/>", "--text");
  EXPECT_TRUE(markup.any());
  auto analysis = analyze_text(markup);
  EXPECT_TRUE(analysis.words.empty());
  EXPECT_TRUE(analysis.semantic.empty());
  EXPECT_EQ(analysis.pauses.size(), 2u);
}

TEST(Markup, ForcedTagsWinOverTheLexicons) {
  auto analysis = analyze_text(parse_markup(
      "I feel [gesture:big]fine. [emotion:anger 0.6]This is lovely.", "--text"));
  bool forced_big = false;
  for (const auto& tag : analysis.semantic)
    if (tag.kind == SemanticKind::big && tag.forced) forced_big = analysis.words[tag.word].text == "fine";
  EXPECT_TRUE(forced_big);
  ASSERT_EQ(analysis.sentences.size(), 2u);
  EXPECT_EQ(analysis.sentences[1].intention, IntentionTag::anger);
  EXPECT_DOUBLE_EQ(analysis.sentences[1].intensity, 0.6);
  for (const auto& i : analysis.intentions) EXPECT_NE(i.tag, IntentionTag::happiness);
  // Emphasis markup on a neutral phrase makes it an emphasis intention.
  auto emphasis = analyze_text(parse_markup("Read the *second* page.", "--text"));
  ASSERT_EQ(emphasis.sentences.size(), 1u);
  EXPECT_EQ(emphasis.sentences[0].intention, IntentionTag::emphasis);
}

}  // namespace
}  // namespace orate::text
