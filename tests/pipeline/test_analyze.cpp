#include <gtest/gtest.h>

#include "orate/core/error.hpp"
#include "orate/pipeline/analyze.hpp"

namespace orate::pipeline {
namespace {

TEST(Analyze, TextOnlyIsSynthesisedWithPhrasesAndFeatures) {
  AnalyzeRequest request;
  request.text = "Hello, I have three ideas.";
  auto analysis = analyze(request);
  EXPECT_EQ(analysis.source, SpeechSource::synthesized);
  EXPECT_EQ(analysis.speech.language, "en-us");
  ASSERT_EQ(analysis.phrases.size(), 2u);
  EXPECT_EQ(analysis.phrases[0].text, "Hello,");
  EXPECT_LT(analysis.phrases[0].end, analysis.phrases[1].start + 1e-9);
  // 30 fps over the whole utterance
  EXPECT_EQ(analysis.features.frame_count,
            static_cast<int>(analysis.speech.audio.duration() * 30.0) + 1);
  auto json = to_json(analysis);
  for (auto key : {"duration", "language", "phonemes", "words", "phrases", "semantic",
                   "intentions", "features"})
    EXPECT_TRUE(json.contains(key)) << key;
  EXPECT_EQ(json["words"].size(), 5u);
  EXPECT_EQ(json["phonemes"][1]["symbol"], "HH");
  EXPECT_EQ(json["features"]["rms"].size(), static_cast<std::size_t>(analysis.features.frame_count));
}

TEST(Analyze, MandarinIsDetected) {
  AnalyzeRequest request;
  request.text = "我有三个想法。";
  auto analysis = analyze(request);
  EXPECT_EQ(analysis.speech.language, "cmn");
  EXPECT_EQ(analysis.speech.words.size(), 6u);
}

TEST(Analyze, AudioAndTextAreAligned) {
  AnalyzeRequest tts;
  tts.text = "Please open the window.";
  tts.tts.voice = "m3";
  auto spoken = analyze(tts);
  AnalyzeRequest request;
  request.text = tts.text;
  request.audio = spoken.speech.audio;
  auto analysis = analyze(request);
  EXPECT_EQ(analysis.source, SpeechSource::aligned);
  EXPECT_GT(analysis.confidence, 0.5);
  EXPECT_EQ(analysis.speech.words.size(), 4u);
}

TEST(Analyze, NonEnglishAudioAloneGivesFeaturesOnly) {
  AnalyzeRequest tts;
  tts.text = "你好";
  auto spoken = analyze(tts);
  AnalyzeRequest request;
  request.audio = spoken.speech.audio;
  request.language = "cmn";
  auto analysis = analyze(request);
  EXPECT_EQ(analysis.source, SpeechSource::audio_only);
  EXPECT_TRUE(analysis.speech.words.empty());
  EXPECT_GT(analysis.features.frame_count, 0);
}

TEST(Analyze, NothingToAnalyseIsAnError) { EXPECT_THROW(analyze(AnalyzeRequest{}), Error); }

}  // namespace
}  // namespace orate::pipeline
