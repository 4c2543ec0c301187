#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "orate/core/error.hpp"
#include "orate/text/analysis.hpp"
#include "orate/text/lexicon.hpp"
#include "test_data.hpp"

namespace orate::text {
namespace {

std::vector<std::string> words_of(const TextAnalysis& a) {
  std::vector<std::string> out;
  for (const auto& w : a.words) out.push_back(w.text);
  return out;
}

std::vector<std::string> kinds_of(const TextAnalysis& a) {
  std::vector<std::string> out;
  for (const auto& t : a.semantic) out.emplace_back(to_string(t.kind));
  return out;
}

bool has_kind(const TextAnalysis& a, SemanticKind kind) {
  for (const auto& t : a.semantic)
    if (t.kind == kind) return true;
  return false;
}

TEST(Segmentation, MandarinIsCutIntoDictionaryWords) {
  auto a = analyze_text("你好，我有三个想法。谢谢你们！");
  EXPECT_EQ(words_of(a), (std::vector<std::string>{"你好", "我", "有", "三个", "想法", "谢谢你们"}));
  for (const auto& w : a.words) EXPECT_EQ(a.text.substr(w.begin, w.end - w.begin), w.text);
  EXPECT_EQ(a.language, "cmn");
  // Set phrases that jieba lists whole are cut where the lexicons know the parts.
  EXPECT_EQ(words_of(analyze_text("请坐下。")), (std::vector<std::string>{"请", "坐下"}));
}

TEST(Phrases, SentencesThenPunctuationThenConjunctions) {
  auto a = analyze_text("Hello, I have three ideas. Dr. Smith agrees! Is it late? "
                        "We walked to the station and then we took the train home.");
  ASSERT_EQ(a.sentences.size(), 4u);
  EXPECT_EQ(a.sentences[1].text, "Dr. Smith agrees!");  // no break after "Dr."
  EXPECT_EQ(a.sentences[1].exclamations, 1);
  EXPECT_TRUE(a.sentences[2].question);
  EXPECT_EQ(a.phrases[0].text, "Hello,");
  EXPECT_EQ(a.phrases[1].text, "I have three ideas.");
  // the clause boundary before "and"
  ASSERT_EQ(a.sentences[3].phrase_count, 2u);
  EXPECT_EQ(a.phrases[a.sentences[3].first_phrase].text, "We walked to the station");
  auto zh = analyze_text("虽然很累，但是我很开心。你呢？");
  ASSERT_EQ(zh.sentences.size(), 2u);
  EXPECT_EQ(zh.sentences[0].phrase_count, 2u);
  EXPECT_TRUE(zh.sentences[1].question);
}

TEST(Phrases, LongPhrasesAreCutEvenly) {
  std::string text;
  for (int i = 0; i < 30; ++i) text += "word ";
  TextOptions options;
  options.max_phrase_words = 12;
  auto a = analyze_text(text, options);
  ASSERT_EQ(a.phrases.size(), 3u);
  for (const auto& p : a.phrases) EXPECT_EQ(p.word_count, 10u);
}

TEST(Semantic, TagsCarryTheirWordAndSpan) {
  auto a = analyze_text("Thank you, put it in front of me.");
  EXPECT_EQ(kinds_of(a), (std::vector<std::string>{"thanks", "forward", "self"}));
  const auto& thanks = a.semantic[0];
  EXPECT_EQ(thanks.text, "Thank you");
  EXPECT_EQ(thanks.word_count, 2u);
  const auto& front = a.semantic[1];
  EXPECT_EQ(front.text, "in front of");
  EXPECT_EQ(a.words[front.word].text, "front");
  // A word carries at most one tag.
  std::set<std::size_t> words;
  for (const auto& t : a.semantic) EXPECT_TRUE(words.insert(t.word).second);
}

TEST(Semantic, NumbersInEveryForm) {
  auto a = analyze_text("I have 3 ideas, the third one is the 2nd best, and five more.");
  EXPECT_EQ(kinds_of(a), (std::vector<std::string>{"self", "three", "three", "two", "five"}));
  auto zh = analyze_text("第三个和两个还有五。");
  EXPECT_EQ(kinds_of(zh), (std::vector<std::string>{"three", "two", "five"}));
}

TEST(Semantic, AmbiguousWordsByContext) {
  EXPECT_TRUE(has_kind(analyze_text("Turn left here."), SemanticKind::left));
  EXPECT_FALSE(has_kind(analyze_text("He left early."), SemanticKind::left));
  EXPECT_TRUE(has_kind(analyze_text("It is on the right."), SemanticKind::right));
  EXPECT_FALSE(has_kind(analyze_text("You are right."), SemanticKind::right));
  EXPECT_FALSE(has_kind(analyze_text("Do it right now."), SemanticKind::right));
  EXPECT_TRUE(has_kind(analyze_text("Stand up."), SemanticKind::up));
  EXPECT_FALSE(has_kind(analyze_text("Never give up."), SemanticKind::up));
  EXPECT_FALSE(has_kind(analyze_text("Wait a second."), SemanticKind::two));
  EXPECT_FALSE(has_kind(analyze_text("I like this one."), SemanticKind::one));
  EXPECT_FALSE(has_kind(analyze_text("You're welcome."), SemanticKind::greeting));
}

TEST(Negation, NotBigIsNeverABigGesture) {
  for (const char* text : {"It is not big.", "It's not very big.", "That isn't a big deal.",
                           "No big deal.", "这个不大。", "这个房间不是很大。"}) {
    EXPECT_FALSE(has_kind(analyze_text(text), SemanticKind::big)) << text;
  }
  EXPECT_TRUE(has_kind(analyze_text("It is big, not small."), SemanticKind::big));
  EXPECT_FALSE(has_kind(analyze_text("Don't stop now."), SemanticKind::stop));
}

TEST(Negation, NotHappyIsNeverHappiness) {
  for (const char* text : {"I am not happy.", "I'm not happy at all.", "I am not very happy.",
                           "I am never happy here.", "I don't feel happy.", "我不高兴。",
                           "我一点也不开心。", "I AM NOT HAPPY!"}) {
    auto a = analyze_text(text);
    for (const auto& s : a.sentences) EXPECT_NE(s.intention, IntentionTag::happiness) << text;
    for (const auto& i : a.intentions) EXPECT_NE(i.tag, IntentionTag::happiness) << text;
  }
  EXPECT_EQ(analyze_text("I am not afraid.").sentences[0].intention, std::nullopt);
}

TEST(Intention, ModifiersRaiseAndShift) {
  auto plain = analyze_text("I am happy.").sentences[0];
  auto very = analyze_text("I am very happy.").sentences[0];
  auto shouted = analyze_text("I am VERY HAPPY!!!").sentences[0];
  ASSERT_EQ(plain.intention, IntentionTag::happiness);
  EXPECT_GT(very.intensity, plain.intensity);
  EXPECT_GT(shouted.intensity, very.intensity);
  EXPECT_LE(shouted.intensity, 1.0);
  auto damped = analyze_text("I am kind of happy.").sentences[0];
  EXPECT_LT(damped.intensity, plain.intensity);
  auto zh_plain = analyze_text("我高兴。").sentences[0];
  auto zh_very = analyze_text("我非常高兴！").sentences[0];
  EXPECT_GT(zh_very.intensity, zh_plain.intensity);
  // "but" shifts the weight to what follows; phrases keep their own tags.
  auto but = analyze_text("I was scared at first, but now I am happy.");
  EXPECT_EQ(but.sentences[0].intention, IntentionTag::happiness);
  ASSERT_EQ(but.intentions.size(), 2u);
  EXPECT_EQ(but.intentions[0].tag, IntentionTag::fear);
  EXPECT_EQ(but.intentions[1].tag, IntentionTag::happiness);
  EXPECT_TRUE(analyze_text("The report is on the desk.").intentions.empty());
}

TEST(BadInput, EmptyTextIsAnEmptyAnalysis) {
  for (const char* text : {"", "   \n ", "?!...", "\xF0\x9F\x98\x80"}) {
    auto a = analyze_text(text);
    EXPECT_TRUE(a.words.empty());
    EXPECT_TRUE(a.semantic.empty());
    EXPECT_TRUE(a.intentions.empty());
    EXPECT_TRUE(a.phrases.empty());
  }
}

TEST(BadInput, InvalidUtf8IsAnErrorWithTheOffset) {
  try {
    analyze_text(parse_markup("ok \xC3\x28 no", "notes.txt"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "notes.txt: invalid UTF-8 at byte 3");
  }
  EXPECT_THROW(analyze_text("bad \xFF"), Error);
}

TEST(BadInput, OneMegabyteWithoutPunctuation) {
  std::string text;
  while (text.size() < 1024 * 1024) text += "the big dog runs left ";
  auto a = analyze_text(text);
  EXPECT_EQ(a.sentences.size(), 1u);
  EXPECT_GT(a.words.size(), 200000u);
  for (const auto& p : a.phrases) EXPECT_LE(p.word_count, 12u);
  EXPECT_EQ(a.phrases.back().end, text.size() - 1);
}

TEST(BadInput, MixedEnglishAndMandarinInOneSentence) {
  auto a = analyze_text("我很happy，let's go左边!");
  EXPECT_EQ(a.language, "cmn");
  EXPECT_EQ(a.sentences.size(), 1u);
  EXPECT_TRUE(has_kind(a, SemanticKind::self));
  EXPECT_TRUE(has_kind(a, SemanticKind::left));
  EXPECT_EQ(a.sentences[0].intention, IntentionTag::happiness);
  for (const auto& w : a.words) EXPECT_EQ(a.text.substr(w.begin, w.end - w.begin), w.text);
}

TEST(Lexicons, InstalledAndFound) {
  EXPECT_GT(vader_lexicon().size(), 7000u);
  EXPECT_NEAR(*vader_lexicon().valence("happy"), 2.7, 1e-9);
  EXPECT_GT(mandarin_dictionary().size(), 300000u);
  EXPECT_TRUE(mandarin_dictionary().log_probability("你好"));
}

TEST(Lexicons, MissingOrMalformedFilesAreClearErrors) {
  try {
    ValenceLexicon::load("/nonexistent/vader_lexicon.txt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("VADER lexicon not found: /nonexistent/vader_lexicon.txt"),
              std::string::npos);
    EXPECT_NE(std::string(e.what()).find("tools/setup.sh"), std::string::npos);
  }
  EXPECT_THROW(WordDictionary::load("/nonexistent/dict.txt"), Error);
  auto dir = test::temp_dir("text-lexicon");
  std::ofstream(dir / "bad.txt") << "good\t1.9\t0.9\t[1]\nbroken line\n";
  try {
    ValenceLexicon::load(dir / "bad.txt");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.txt: line 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace orate::text
