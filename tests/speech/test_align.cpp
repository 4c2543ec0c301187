#include <gtest/gtest.h>

#include <cmath>

#include "orate/audio/audio.hpp"
#include "orate/core/error.hpp"
#include "orate/speech/align.hpp"
#include "orate/speech/tts.hpp"
#include "test_data.hpp"

namespace orate::speech {
namespace {

// Word-boundary error allowed between a known timing and an alignment of the same speech.
constexpr Seconds kWordBoundaryTolerance = 0.060;

const char* kSentence = "The quick brown fox jumps over the lazy dog near the river bank.";

// Mean absolute difference of word starts and ends between two tracks of the same words.
double mean_word_boundary_error(const SpeechTrack& reference, const SpeechTrack& aligned) {
  EXPECT_EQ(reference.words.size(), aligned.words.size());
  double total = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < std::min(reference.words.size(), aligned.words.size()); ++i) {
    total += std::abs(reference.words[i].start - aligned.words[i].start);
    total += std::abs(reference.words[i].end - aligned.words[i].end);
    count += 2;
  }
  return count ? total / count : 1e9;
}

SpeechTrack other_voice(const std::string& text, const std::string& language = "en-us") {
  TtsOptions options;
  options.language = language;
  options.voice = "f3";
  options.rate_wpm = 150;
  options.pitch = 70;
  return synthesize(text, options);
}

TEST(Align, AcousticRecoversSyntheticTimings) {
  auto speech = other_voice(kSentence);
  auto result = align(speech.audio, kSentence, {});
  EXPECT_EQ(result.method, AlignMethod::acoustic);
  EXPECT_GT(result.confidence, 0.5);
  EXPECT_NO_THROW(check_track(result.track));
  EXPECT_LT(mean_word_boundary_error(speech, result.track), kWordBoundaryTolerance);
}

TEST(Align, FliteSpeechAlignsToo) {
  TtsOptions flite;
  flite.engine = TtsEngine::flite;
  auto speech = synthesize(kSentence, flite);
  for (auto method : {AlignMethod::acoustic, AlignMethod::dtw}) {
    AlignOptions options;
    options.method = method;
    auto result = align(speech.audio, kSentence, options);
    EXPECT_LT(mean_word_boundary_error(speech, result.track), kWordBoundaryTolerance)
        << to_string(method);
  }
}

TEST(Align, MandarinByTimeWarping) {
  const std::string text = "今天天气很好，我们一起去公园散步吧。";
  auto speech = other_voice(text, "cmn");
  AlignOptions options;
  options.language = "cmn";
  auto result = align(speech.audio, text, options);
  EXPECT_EQ(result.method, AlignMethod::dtw);
  EXPECT_NO_THROW(check_track(result.track));
  EXPECT_LT(mean_word_boundary_error(speech, result.track), kWordBoundaryTolerance);
}

TEST(Align, MismatchedTranscriptIsRefused) {
  auto speech = other_voice(kSentence);
  const std::string wrong = "Seven silver spoons were stolen from my grandmother yesterday.";
  try {
    align(speech.audio, wrong, {});
    FAIL() << "a wrong transcript was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does not seem to match"), std::string::npos);
  }
  AlignOptions lenient;
  lenient.strict = false;
  auto result = align(speech.audio, wrong, lenient);
  EXPECT_LT(result.confidence, 0.5);
}

TEST(Align, BadAudioIsRefused) {
  audio::AudioBuffer empty;
  EXPECT_THROW(align(empty, "hello", {}), Error);
  audio::AudioBuffer silent;
  silent.samples.assign(16000, 0.0f);
  EXPECT_THROW(align(silent, "hello", {}), Error);
  auto speech = other_voice("hello there");
  EXPECT_THROW(align(speech.audio, "", {}), Error);
  AlignOptions mandarin_acoustic;
  mandarin_acoustic.language = "cmn";
  mandarin_acoustic.method = AlignMethod::acoustic;
  EXPECT_THROW(align(speech.audio, "你好", mandarin_acoustic), Error);
}

TEST(Align, GentleSampleWordBoundaries) {
  auto wav = test::data_file("speech/tts-alignment-sample/tts.wav");
  if (wav.empty()) GTEST_SKIP() << "shared data not available";
  auto speech = audio::load_audio(wav);
  const std::string transcript =
      "Nice to meet you all, this is a TTS synthesized audio for The DiffuseStyleGesture+ "
      "entry to the GENEA Challenge 2023 demo video.";
  auto result = align(speech, transcript, {});
  ASSERT_GE(result.track.words.size(), 20u);
  // Gentle: "Nice" 0.13-0.43, "meet" 0.54-0.76, "Challenge" 6.77-7.61
  EXPECT_NEAR(result.track.words[0].start, 0.13, 0.05);
  EXPECT_NEAR(result.track.words[2].start, 0.54, 0.05);
  EXPECT_NEAR(result.track.words[2].end, 0.76, 0.05);
}

TEST(Recognize, EnglishFindsMostWords) {
  auto speech = other_voice("Nice to meet you all. This is a demo of speech recognition.");
  auto result = recognize(speech.audio, {});
  EXPECT_FALSE(result.text.empty());
  EXPECT_NE(result.text.find("meet"), std::string::npos) << result.text;
  EXPECT_FALSE(result.alignment.track.words.empty());
}

TEST(Recognize, OtherLanguagesGiveNoWords) {
  auto speech = other_voice("你好", "cmn");
  auto result = recognize(speech.audio, {"cmn"});
  EXPECT_TRUE(result.text.empty());
  EXPECT_TRUE(result.alignment.track.words.empty());
}

}  // namespace
}  // namespace orate::speech
