#include <gtest/gtest.h>

#include "orate/core/error.hpp"
#include "orate/speech/phonemes.hpp"
#include "orate/speech/tts.hpp"

namespace orate::speech {
namespace {

std::vector<std::string> word_texts(const SpeechTrack& track) {
  std::vector<std::string> out;
  for (const auto& w : track.words) out.push_back(w.value.text);
  return out;
}

std::vector<std::string> phonemes_of_word(const SpeechTrack& track, int word) {
  std::vector<std::string> out;
  for (const auto& p : track.phonemes)
    if (p.value.word == word) out.push_back(p.value.symbol);
  return out;
}

TEST(Tts, EnglishTrackHasWordsPhonemesAndAudio) {
  auto track = synthesize("Bob sat on the mat.", {});
  EXPECT_NO_THROW(check_track(track));
  EXPECT_EQ(track.language, "en-us");
  EXPECT_EQ(track.audio.sample_rate, audio::kInternalSampleRate);
  EXPECT_GT(track.audio.duration(), 0.5);
  EXPECT_EQ(word_texts(track), (std::vector<std::string>{"Bob", "sat", "on", "the", "mat"}));
  EXPECT_EQ(phonemes_of_word(track, 0), (std::vector<std::string>{"B", "AA", "B"}));
  // espeak reports "on the" as one word: the track splits it back.
  EXPECT_EQ(phonemes_of_word(track, 2).back(), "N");
  EXPECT_EQ(phonemes_of_word(track, 2).size(), 2u);
  EXPECT_EQ(phonemes_of_word(track, 3), (std::vector<std::string>{"DH", "AH"}));
  EXPECT_EQ(track.phonemes.front().value.symbol, "SIL");
  EXPECT_EQ(track.phonemes.back().value.symbol, "SIL");
}

TEST(Tts, StressIsMarkedOnVowels) {
  auto track = synthesize("banana", {});
  int primary = 0;
  for (const auto& p : track.phonemes) primary += p.value.stress == 1;
  EXPECT_EQ(primary, 1);
}

TEST(Tts, NumbersAreOneWordWithTheirSpokenPhonemes) {
  auto track = synthesize("I have 3 ideas", {});
  ASSERT_EQ(track.words.size(), 4u);
  EXPECT_EQ(track.words[2].value.text, "3");
  EXPECT_EQ(phonemes_of_word(track, 2), (std::vector<std::string>{"TH", "R", "IY"}));
}

TEST(Tts, MandarinSpeaksCharactersNotPinyinAsEnglish) {
  TtsOptions options;
  options.language = "cmn";
  auto track = synthesize("你好，我有三个想法。", options);
  EXPECT_NO_THROW(check_track(track));
  ASSERT_EQ(track.words.size(), 8u);
  EXPECT_EQ(phonemes_of_word(track, 0), (std::vector<std::string>{"N", "IY"}));  // ni, not "nithree"
  EXPECT_EQ(phonemes_of_word(track, 4), (std::vector<std::string>{"S", "AA", "N"}));  // san
}

TEST(Tts, RateChangesDuration) {
  TtsOptions slow, fast;
  slow.rate_wpm = 100;
  fast.rate_wpm = 300;
  auto a = synthesize("This is a sentence of some length.", slow);
  auto b = synthesize("This is a sentence of some length.", fast);
  EXPECT_GT(a.audio.duration(), 1.8 * b.audio.duration());
}

TEST(Tts, FliteGivesItsSegmentTimings) {
  TtsOptions options;
  options.engine = TtsEngine::flite;
  auto track = synthesize("Bob sat on the mat.", options);
  EXPECT_NO_THROW(check_track(track));
  EXPECT_EQ(word_texts(track), (std::vector<std::string>{"Bob", "sat", "on", "the", "mat"}));
  EXPECT_EQ(phonemes_of_word(track, 0), (std::vector<std::string>{"B", "AA", "B"}));
}

TEST(Tts, BadInputIsRefusedWithAMessage) {
  struct Case {
    std::string text;
    TtsOptions options;
    std::string message;
  };
  TtsOptions unknown_language;
  unknown_language.language = "xx-nowhere";
  TtsOptions unknown_voice;
  unknown_voice.voice = "nonexistent";
  TtsOptions flite_mandarin;
  flite_mandarin.engine = TtsEngine::flite;
  flite_mandarin.language = "cmn";
  TtsOptions bad_rate;
  bad_rate.rate_wpm = 10;
  const Case cases[] = {
      {"", {}, "text is empty"},
      {"  \n ", {}, "text is empty"},
      {"?!?!", {}, "no words"},
      {"\xF0\x9F\x98\x80", {}, "no words"},
      {"bad \xC3", {}, "invalid UTF-8"},
      {std::string(kMaxTextBytes + 1, 'a'), {}, "limit"},
      {"hello", unknown_language, "unknown language 'xx-nowhere'"},
      {"hello", unknown_voice, "unknown voice 'nonexistent'"},
      {"hello", flite_mandarin, "English only"},
      {"hello", bad_rate, "out of range"},
  };
  for (const auto& c : cases) {
    try {
      synthesize(c.text, c.options);
      ADD_FAILURE() << "no error for " << c.text.substr(0, 20);
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
}

TEST(Tts, LanguagesIncludeEnglishAndMandarin) {
  auto languages = tts_languages();
  EXPECT_NE(std::find(languages.begin(), languages.end(), "en-us"), languages.end());
  EXPECT_NE(std::find(languages.begin(), languages.end(), "cmn"), languages.end());
}

}  // namespace
}  // namespace orate::speech
