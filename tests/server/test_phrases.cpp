// split_utterance: the pieces the live server speaks one after another (phrases.hpp).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "orate/server/phrases.hpp"
#include "orate/text/markup.hpp"

namespace orate::server {
namespace {

using ::testing::ElementsAre;
using Pieces = std::vector<std::string>;

std::string join(const Pieces& pieces, const std::string& separator = " ") {
  std::string out;
  for (const std::string& p : pieces) {
    if (!out.empty()) out += separator;
    out += p;
  }
  return out;
}

std::string without_space(std::string_view s) {
  std::string out;
  for (char c : s)
    if (c != ' ' && c != '\t' && c != '\n' && c != '\r') out += c;
  return out;
}

// `count` words "w1 w2 ...", starting at `first`.
std::string words(int first, int count) {
  std::string out;
  for (int k = 0; k < count; ++k) {
    if (k) out += ' ';
    out += "w" + std::to_string(first + k);
  }
  return out;
}

TEST(SplitUtterance, CutsAtSentenceEnds) {
  EXPECT_THAT(split_utterance("Hello there. I have *three* ideas!", true),
              ElementsAre("Hello there.", "I have *three* ideas!"));
  EXPECT_THAT(split_utterance("One? Two! Three.", true), ElementsAre("One?", "Two!", "Three."));
  // Repeated marks and closing quotes stay with their sentence.
  EXPECT_THAT(split_utterance("Really?! \"Yes.\" (Fine.) Ok", true),
              ElementsAre("Really?!", "\"Yes.\"", "(Fine.)", "Ok"));
  // A mark not followed by a space or the end is no sentence end.
  EXPECT_THAT(split_utterance("It costs 3.50 today.", true), ElementsAre("It costs 3.50 today."));
  EXPECT_THAT(split_utterance("See example.com for more", true),
              ElementsAre("See example.com for more"));
  // Whitespace between pieces is dropped; a text without a sentence end is one piece.
  EXPECT_THAT(split_utterance("  First.\n\n  Second  ", true), ElementsAre("First.", "Second"));
  EXPECT_THAT(split_utterance("no end at all", true), ElementsAre("no end at all"));
  EXPECT_TRUE(split_utterance("", true).empty());
  EXPECT_TRUE(split_utterance("   ", true).empty());
}

TEST(SplitUtterance, CutsAtFullWidthPunctuation) {
  // 。！？ end sentences without a space after them.
  const std::string text = "你好。我很好！你呢？好";
  EXPECT_THAT(split_utterance(text, true), ElementsAre("你好。", "我很好！", "你呢？", "好"));
  EXPECT_EQ(join(split_utterance(text, true), ""), text);
  // Full-width clause marks (，；：、) are cut points of a long sentence only.
  EXPECT_THAT(split_utterance("一，二。", true), ElementsAre("一，二。"));
}

TEST(SplitUtterance, CutsLongSentencesAtClauseMarks) {
  const SplitOptions small{.max_words = 6, .min_words = 3};
  // 10 words, a comma after the fifth: cut there.
  EXPECT_THAT(split_utterance(words(1, 5) + ", " + words(6, 5) + ".", true, small),
              ElementsAre(words(1, 5) + ",", words(6, 5) + "."));
  // Semicolons and colons too.
  EXPECT_THAT(split_utterance(words(1, 4) + "; " + words(5, 4) + ": " + words(9, 4) + ".", true,
                              small),
              ElementsAre(words(1, 4) + ";", words(5, 4) + ":", words(9, 4) + "."));
  // A short sentence keeps its commas.
  EXPECT_THAT(split_utterance("one, two three, four five.", true, small),
              ElementsAre("one, two three, four five."));
  // No cut that leaves fewer than min_words on either side.
  EXPECT_THAT(split_utterance(words(1, 2) + ", " + words(3, 8) + ".", true, small),
              ElementsAre(words(1, 2) + ", " + words(3, 8) + "."));
  EXPECT_THAT(split_utterance(words(1, 8) + ", " + words(9, 2) + ".", true, small),
              ElementsAre(words(1, 8) + ", " + words(9, 2) + "."));
  // A comma inside a number is no clause mark.
  EXPECT_THAT(split_utterance(words(1, 5) + " 1,000 " + words(6, 5) + ".", true, small),
              ElementsAre(words(1, 5) + " 1,000 " + words(6, 5) + "."));

  // The defaults (20, 4): a 30-word sentence with a comma in the middle is cut there, every
  // piece has at least min_words words, and at most max_words when the commas allow it.
  const std::string long_sentence = words(1, 15) + ", " + words(16, 15) + ".";
  EXPECT_THAT(split_utterance(long_sentence, true),
              ElementsAre(words(1, 15) + ",", words(16, 15) + "."));
  std::string many_clauses;
  for (int k = 0; k < 10; ++k) many_clauses += words(5 * k + 1, 5) + (k < 9 ? ", " : ".");
  const Pieces pieces = split_utterance(many_clauses, true);
  const SplitOptions defaults;
  ASSERT_GT(pieces.size(), 1u);
  for (const std::string& p : pieces) {
    const auto count = std::count(p.begin(), p.end(), 'w');
    EXPECT_GE(count, defaults.min_words) << p;
    EXPECT_LE(count, defaults.max_words) << p;
  }
  EXPECT_EQ(join(pieces), many_clauses);
}

TEST(SplitUtterance, NeverCutsInsideMarkup) {
  // Inside [..] and <..>.
  EXPECT_THAT(split_utterance("Look [gesture:left. right] there. Now.", true),
              ElementsAre("Look [gesture:left. right] there.", "Now."));
  EXPECT_THAT(split_utterance("Wait <break time=\"1. 5s\"/> here. Go.", true),
              ElementsAre("Wait <break time=\"1. 5s\"/> here.", "Go."));
  // Inside an <emphasis> element and a *..* span.
  EXPECT_THAT(split_utterance("I said <emphasis>stop. Right now. Please</emphasis> to him. Ok.", true),
              ElementsAre("I said <emphasis>stop. Right now. Please</emphasis> to him.", "Ok."));
  EXPECT_THAT(split_utterance("I said *stop. Right now. Please* to him. Ok.", true),
              ElementsAre("I said *stop. Right now. Please* to him.", "Ok."));
  // Nor at their clause marks in a long sentence.
  const SplitOptions small{.max_words = 6, .min_words = 3};
  const std::string emphasised = "*" + words(1, 5) + ", " + words(6, 5) + "*.";
  EXPECT_THAT(split_utterance(emphasised, true, small), ElementsAre(emphasised));
  // A star that opens no span (not before a word) is text: 5 * 3.
  EXPECT_THAT(split_utterance("Five * three. Is fifteen.", true),
              ElementsAre("Five * three.", "Is fifteen."));
  // An escaped bracket is text, not markup: the sentence after it is cut.
  EXPECT_THAT(split_utterance("A \\[note. Here.", true), ElementsAre("A \\[note.", "Here."));
}

TEST(SplitUtterance, RepeatsAClosedEmotionInEveryPiece) {
  const Pieces pieces =
      split_utterance("[emotion:happiness 0.8]I am glad. You came. [/emotion]Bye now.", true);
  ASSERT_EQ(pieces.size(), 3u);
  EXPECT_EQ(pieces[0], "[emotion:happiness 0.8]I am glad.");
  EXPECT_EQ(pieces[1], "[emotion:happiness 0.8]You came.");
  EXPECT_THAT(pieces[2], ::testing::EndsWith("[/emotion]Bye now."));
  // Every piece parses alone (its [/emotion] has its tag) and covers the same span of speech.
  for (const std::string& p : pieces) EXPECT_NO_THROW(text::parse_markup(p, "piece")) << p;
  const text::Markup second = text::parse_markup(pieces[1], "piece");
  ASSERT_EQ(second.emotions.size(), 1u);
  EXPECT_EQ(second.emotions[0].begin, 0u);

  // Across a clause cut of a long sentence too.
  const SplitOptions small{.max_words = 6, .min_words = 3};
  const Pieces clauses = split_utterance(
      "[emotion:anger]" + words(1, 5) + ", " + words(6, 5) + "[/emotion].", true, small);
  EXPECT_THAT(clauses, ElementsAre("[emotion:anger]" + words(1, 5) + ",",
                                   "[emotion:anger]" + words(6, 5) + "[/emotion]."));
  for (const std::string& p : clauses) EXPECT_NO_THROW(text::parse_markup(p, "piece")) << p;

  // An emotion without [/emotion] ends with its sentence: not repeated.
  EXPECT_THAT(split_utterance("[emotion:fear]I am scared. You are not.", true),
              ElementsAre("[emotion:fear]I am scared.", "You are not."));
  // Reopened before any close: the first one ends at its sentence.
  EXPECT_THAT(split_utterance("[emotion:fear]One. [emotion:sadness]Two. Three.[/emotion]", true),
              ElementsAre("[emotion:fear]One.", "[emotion:sadness]Two.",
                          "[emotion:sadness]Three.[/emotion]"));
}

// docs/markup.md: an [emotion:..] without [/emotion] lasts to the end of its sentence, so a
// sentence cut at a comma keeps it in the second piece too. Enable once scan() (phrases.cpp) also
// carries an unclosed emotion across clause boundaries (it does only for a later [/emotion]).
TEST(SplitUtterance, RepeatsAnUnclosedEmotionAcrossAClauseCut) {
  const SplitOptions small{.max_words = 6, .min_words = 3};
  EXPECT_THAT(split_utterance("[emotion:fear]" + words(1, 5) + ", " + words(6, 5) + ". Calm now.",
                              true, small),
              ElementsAre("[emotion:fear]" + words(1, 5) + ",", "[emotion:fear]" + words(6, 5) + ".",
                          "Calm now."));
}

TEST(SplitUtterance, MergesPiecesWithoutWords) {
  // Into the piece before.
  EXPECT_THAT(split_utterance("Hello. ... Bye.", true), ElementsAre("Hello. ...", "Bye."));
  EXPECT_THAT(split_utterance("Hello. [pause 1s]. Bye.", true),
              ElementsAre("Hello. [pause 1s].", "Bye."));
  EXPECT_THAT(split_utterance("Hello. <break/>! Bye.", true), ElementsAre("Hello. <break/>!", "Bye."));
  // A leading one into the piece after.
  EXPECT_THAT(split_utterance("!!! Hello. Bye.", true), ElementsAre("!!! Hello.", "Bye."));
  EXPECT_THAT(split_utterance("[pause 1s]. Hello.", true), ElementsAre("[pause 1s]. Hello."));
  // Every piece has a word outside markup.
  for (const char* text :
       {"Hi. [pause 2s]. [pause 1s]. *Yes*. ...", "... ! ? Ok.", "[gesture:yes]. Yes. !"}) {
    const Pieces pieces = split_utterance(text, true);
    ASSERT_FALSE(pieces.empty()) << text;
    for (const std::string& p : pieces)
      EXPECT_NE(text::parse_markup(p, "piece").text.find_first_of(
                    "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"),
                std::string::npos)
          << text << " -> '" << p << "'";
  }
}

TEST(SplitUtterance, WithoutMarkupBracketsAndStarsAreText) {
  // [pause 1s]. has words when it is not markup: a piece of its own.
  EXPECT_THAT(split_utterance("Hello. [pause 1s]. Bye.", false),
              ElementsAre("Hello.", "[pause 1s].", "Bye."));
  EXPECT_THAT(split_utterance("I said *stop. Now.* Ok.", false),
              ElementsAre("I said *stop.", "Now.* Ok."));
  EXPECT_THAT(split_utterance("Look [here. There] now.", false),
              ElementsAre("Look [here.", "There] now."));
  // No emotion is repeated.
  EXPECT_THAT(split_utterance("[emotion:fear]One. Two.[/emotion]", false),
              ElementsAre("[emotion:fear]One.", "Two.[/emotion]"));
}

TEST(SplitUtterance, PiecesConcatenateToTheText) {
  // Less the whitespace between pieces (single spaces here) and the repeated emotion tags.
  const std::vector<std::string> texts = {
      "Hello there. I have *three* ideas!",
      "One. Two? Three! Four... Five?! \"Six.\" (Seven.)",
      "Look [gesture:left]there. [pause 600ms] <emphasis>Now</emphasis>! [emotion:fear 0.8]I am scared.",
      words(1, 15) + ", " + words(16, 15) + "; " + words(31, 25) + ".",
      "... Hello. ... Bye. !!!",
      "*One two. Three* four. Five <emphasis>six. Seven</emphasis> eight.",
      "Escaped \\* star. And \\[bracket. Done.",
      "Unclosed [bracket. And more. Text",
      "Unclosed *star. And more. Text",
  };
  for (const std::string& text : texts)
    for (bool markup : {true, false}) {
      const Pieces pieces = split_utterance(text, markup);
      EXPECT_EQ(join(pieces), text) << (markup ? "markup: " : "plain: ") << text;
      for (const std::string& p : pieces) {
        EXPECT_FALSE(p.empty());
        EXPECT_NE(p.front(), ' ');
        EXPECT_NE(p.back(), ' ');
      }
    }
  // With the repeated emotion tags, once they are taken out of the pieces after the first.
  const std::string emotional =
      "[emotion:sadness 0.5]I lost it. It was mine. I miss it.[/emotion] Anyway. Let us go.";
  const Pieces pieces = split_utterance(emotional, true);
  ASSERT_GT(pieces.size(), 3u);
  std::string joined = pieces[0];
  const std::string tag = "[emotion:sadness 0.5]";
  for (std::size_t k = 1; k < pieces.size(); ++k) {
    std::string p = pieces[k];
    if (k < 3) {
      ASSERT_TRUE(p.starts_with(tag)) << p;
      p = p.substr(tag.size());
    }
    joined += " " + p;
  }
  EXPECT_EQ(without_space(joined), without_space(emotional));
  EXPECT_EQ(joined, emotional);
}

// --- find_pause_cut: arriving speech cut at its pauses ---

constexpr int kRate = 16000;

// Tone (speech stand-in) and silence, in seconds: {seconds, amplitude}, ...
std::vector<float> signal(std::initializer_list<std::pair<double, float>> parts) {
  std::vector<float> out;
  for (const auto& [seconds, amplitude] : parts) {
    const auto n = static_cast<std::size_t>(seconds * kRate);
    for (std::size_t i = 0; i < n; ++i)
      out.push_back(amplitude * static_cast<float>(std::sin(2.0 * 3.14159265358979 * 220.0 *
                                                            static_cast<double>(out.size()) / kRate)));
  }
  return out;
}

std::size_t at(double seconds) { return static_cast<std::size_t>(seconds * kRate); }

TEST(FindPauseCut, CutsInsideTheFirstLongEnoughPause) {
  const std::vector<float> s = signal({{1.5, 0.5f}, {0.5, 0.0f}, {1.0, 0.5f}});
  const auto cut = find_pause_cut(s, kRate, 0);
  ASSERT_TRUE(cut.has_value());
  EXPECT_GT(*cut, at(1.5));
  EXPECT_LT(*cut, at(2.0));
  // From the cut on there is no further pause.
  EXPECT_FALSE(find_pause_cut(s, kRate, *cut).has_value());
  // Quiet speech too: the threshold follows the level.
  const std::vector<float> quiet = signal({{1.5, 0.02f}, {0.5, 0.0f}, {1.0, 0.02f}});
  const auto quiet_cut = find_pause_cut(quiet, kRate, 0);
  ASSERT_TRUE(quiet_cut.has_value());
  EXPECT_GT(*quiet_cut, at(1.5));
  EXPECT_LT(*quiet_cut, at(2.0));
}

TEST(FindPauseCut, NeedsALongPauseAfterEnoughSpeech) {
  // No pause; a pause shorter than min_pause_seconds; one that has not lasted long enough yet.
  EXPECT_FALSE(find_pause_cut(signal({{3.0, 0.5f}}), kRate, 0).has_value());
  EXPECT_FALSE(find_pause_cut(signal({{1.5, 0.5f}, {0.1, 0.0f}, {1.0, 0.5f}}), kRate, 0).has_value());
  EXPECT_FALSE(find_pause_cut(signal({{1.5, 0.5f}, {0.15, 0.0f}}), kRate, 0).has_value());
  // A pause before min_speech_seconds of speech is no cut; a later one is.
  const std::vector<float> s = signal({{0.5, 0.5f}, {0.5, 0.0f}, {1.0, 0.5f}, {0.5, 0.0f}, {0.5, 0.5f}});
  const auto cut = find_pause_cut(s, kRate, 0);
  ASSERT_TRUE(cut.has_value());
  EXPECT_GT(*cut, at(2.0));
  EXPECT_LT(*cut, at(2.5));
  // Options.
  const PauseCutOptions eager{.min_speech_seconds = 0.25, .min_pause_seconds = 0.25};
  const auto early = find_pause_cut(s, kRate, 0, eager);
  ASSERT_TRUE(early.has_value());
  EXPECT_GT(*early, at(0.5));
  EXPECT_LT(*early, at(1.0));
  // Nothing to cut.
  EXPECT_FALSE(find_pause_cut({}, kRate, 0).has_value());
  EXPECT_FALSE(find_pause_cut(s, kRate, s.size()).has_value());
  EXPECT_FALSE(find_pause_cut(s, 0, 0).has_value());
}

TEST(FindPauseCut, CutsArrivingSpeechIntoPieces) {
  // Three phrases with pauses: cut twice, each piece starting where the last ended.
  const std::vector<float> s =
      signal({{1.2, 0.4f}, {0.4, 0.0f}, {1.3, 0.4f}, {0.6, 0.0f}, {1.1, 0.4f}});
  std::vector<std::size_t> cuts;
  std::size_t done = 0;
  while (const auto cut = find_pause_cut(s, kRate, done)) {
    ASSERT_GT(*cut, done);
    cuts.push_back(*cut);
    done = *cut;
    ASSERT_LT(cuts.size(), 10u);
  }
  ASSERT_EQ(cuts.size(), 2u);
  EXPECT_GT(cuts[0], at(1.2));
  EXPECT_LT(cuts[0], at(1.6));
  EXPECT_GT(cuts[1], at(2.9));
  EXPECT_LT(cuts[1], at(3.5));
}

TEST(PauseFinder, CutsChunkedSpeechWhereTheWholeSearchDoes) {
  // The same speech arriving in chunks of odd sizes (not whole 20 ms windows), cut as it comes,
  // as the server does: the same cuts as find_pause_cut over all of it.
  const std::vector<float> s =
      signal({{1.2, 0.4f}, {0.4, 0.0f}, {1.3, 0.4f}, {0.6, 0.0f}, {1.1, 0.4f}, {0.5, 0.0f}});
  std::vector<std::size_t> expected;
  std::size_t done = 0;
  while (const auto cut = find_pause_cut(s, kRate, done)) expected.push_back(done = *cut);
  ASSERT_EQ(expected.size(), 3u);
  PauseFinder finder(kRate);
  std::vector<std::size_t> cuts;
  std::size_t kept_from = 0;  // s[kept_from ...] is what has not been cut off
  for (std::size_t at = 0; at < s.size(); at += 777) {
    const auto chunk = std::span<const float>(s).subspan(at, std::min<std::size_t>(777, s.size() - at));
    finder.append(chunk);
    while (const auto cut = finder.find()) {
      cuts.push_back(kept_from + *cut);
      kept_from += *cut;
      finder.drop(*cut);
      ASSERT_LT(cuts.size(), 10u);
    }
  }
  EXPECT_EQ(cuts, expected);
  PauseFinder no_rate(0);
  no_rate.append(s);
  EXPECT_FALSE(no_rate.find().has_value());
}

}  // namespace
}  // namespace orate::server
